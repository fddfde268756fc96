#pragma once
// One image matched against several map tiles: solve each tile on its own, then once more on
// the union of the inliers of the tiles that agree (the paper's final step, which takes every
// tile's inliers, is the `all_tiles` choice).
#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "trafficloc/pose/focal_search.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"

namespace trafficloc {

struct TileMatches {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;  // world frame (not the tile's normalised frame)
  std::vector<float> quality;           // optional, per match: PROSAC order (pnp_ransac.hpp)
};

// Which tiles' inliers the final solve takes.
enum class FinalSolve {
  // The tile whose pose explains the most matches of all tiles leads; a tile joins it when at
  // least half of its own inliers reproject within the threshold under the leader's pose.
  agreeing_tiles,
  all_tiles,  // every tile with a pose (the paper)
};

struct MatchRef {
  std::uint32_t tile = 0, match = 0;
  bool operator==(const MatchRef&) const = default;
};

struct MultiTileEstimate {
  std::vector<PoseEstimate> per_tile;     // one per tile, inliers index that tile's matches
  PoseEstimate overall;                   // inliers index `overall_matches`
  std::vector<MatchRef> overall_matches;  // the matches of the final solve
  std::vector<MatchRef> overall_inliers;  // overall.inliers mapped back to (tile, match)
  std::vector<FocalCandidate> focal_candidates;  // unknown focal: the search's candidates
};

// When no tile yields a pose, the final solve runs on every match of every tile.
MultiTileEstimate estimate_pose_multi_tile(const std::vector<TileMatches>& tiles, const Intrinsics& K,
                                           const PnpOptions& options = {},
                                           FinalSolve final_solve = FinalSolve::agreeing_tiles);

// Unknown focal: the focal is searched on the matches of all tiles together (focal_search.hpp),
// the per-tile and final solves above run with it, and the final pose and focal are refined
// jointly on the union of inliers. width x height: the image the pixels belong to.
MultiTileEstimate estimate_pose_multi_tile_unknown_focal(const std::vector<TileMatches>& tiles, int width, int height,
                                                         const FocalSearchOptions& options = {},
                                                         FinalSolve final_solve = FinalSolve::agreeing_tiles);

}  // namespace trafficloc
