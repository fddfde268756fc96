#pragma once
// The candidate poses of one image and how they are ranked: the multi-tile solve's pose and the
// best poses of distinct headings of every used tile and of all their matches together, each
// refined on all the matches and scored by the network's dense evidence (pose_score.hpp).
#include <functional>
#include <string>
#include <vector>

#include "trafficloc/localize/pose_score.hpp"
#include "trafficloc/pose/multi_tile.hpp"
#include "trafficloc/pose/pose_hypotheses.hpp"

namespace trafficloc::localize {

// One candidate pose, refined and judged on all the used tiles' matches.
struct PoseHypothesis {
  PoseEstimate pose;  // inliers index the matches it was judged on
  PoseScore score;
  std::string source;  // "final solve", "tile N", "tile N heading K", "all matches heading K"
};

// The score of a pose with its inliers among the matches.
using HypothesisScore = std::function<PoseScore(const Pose& T_cam_world, int inliers)>;

// used[i]: the matches of map tile used_tiles[i]; all: their concatenation. Duplicates (within
// 1 deg and 0.25 m) are dropped; best score first.
std::vector<PoseHypothesis> pose_hypotheses(const MultiTileEstimate& estimate, const std::vector<TileMatches>& used,
                                            const std::vector<int>& used_tiles, const TileMatches& all,
                                            const Intrinsics& K, const PnpOptions& pnp,
                                            const HypothesisOptions& options, const HypothesisScore& score);

// Within `degrees` of rotation and `metres` between the camera centres.
bool poses_within(const PoseEstimate& a, const PoseEstimate& b, double degrees, double metres);

// How far the first (best) of `sorted` leads the best one that is a different camera (more than
// 10 deg or 5 m away: another arm, another corner); its own score when there is none, 0 for
// none at all. Small when the evidence cannot tell them apart.
double score_margin(const std::vector<PoseHypothesis>& sorted);

}  // namespace trafficloc::localize
