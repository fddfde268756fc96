#pragma once
// Guided re-matching: from a candidate pose, every group of a tile that the pose puts in the
// image (and the network does not rule out of the frustum) is matched again by the fine step in
// a window at its projected position, and the pose is solved again on those matches; repeated
// while the inliers grow. Near the right pose (within the window's reach, a degree or two) it
// gathers many inliers and refines the pose. It does not tell right poses from wrong ones: a
// window where the network finds nothing returns about its centre, the hypothesis's own
// projection, so every hypothesis gathers chance inliers (on val, choosing by its count
// registered 9.5 % of the images against 41.7 % by the pose score: docs/accuracy.md). The
// localizer therefore refines only the chosen pose with it.
#include <Eigen/Core>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/tiling.hpp"
#include "trafficloc/model/trafficloc_net.hpp"
#include "trafficloc/pose/multi_tile.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"

namespace trafficloc::localize {

// The network's input image inside the user's: input pixel = (network pixel + 0.5) s - 0.5 + x0.
struct NetworkCrop {
  double x0 = 0, y0 = 0, sx = 1, sy = 1;
  int width = 0, height = 0;  // the network's input size
  Eigen::Vector2d to_input(double u, double v) const { return {(u + 0.5) * sx - 0.5 + x0, (v + 0.5) * sy - 0.5 + y0}; }
  // The intrinsics of the network image from those of the input image.
  Intrinsics to_network(const Intrinsics& K) const {
    return {K.fx / sx, K.fy / sy, (K.cx - x0 + 0.5) / sx - 0.5, (K.cy - y0 + 0.5) / sy - 0.5, width, height};
  }
};

// The top-left fine-map cell of the w x w window centred on network pixel (u, v), kept inside
// the fine map.
Eigen::Vector2i fine_window_at(const model::ModelConfig& config, double u, double v);

// What guided matching needs of one tile: the network's outputs and the tile's groups.
struct GuidedTile {
  const model::TileOutput* output = nullptr;
  const model::TileInput* input = nullptr;
  const TileNormalisation* normalisation = nullptr;
  std::vector<float> in_frustum;  // per group
};

struct GuidedOptions {
  bool refine = true;           // re-match the chosen pose
  int rounds = 3;               // re-match and solve at most this often, while the inliers grow
  float min_in_frustum = 0.1f;  // groups the network rules out below this are not re-matched
  double min_depth = 0.5;       // m
};

// The fine matches (input-image pixels, world points) of every group of `tile` that T_cam_world
// puts inside the network image (K: the input image's intrinsics); quality: the groups'
// in-frustum probabilities.
TileMatches guided_matches(const model::TrafficLocNet& net, const model::EncodedImage& image, const GuidedTile& tile,
                           const Pose& T_cam_world, const Intrinsics& K, const NetworkCrop& crop,
                           const GuidedOptions& options = {});

struct GuidedResult {
  PoseEstimate pose;    // inliers index `matches`
  TileMatches matches;  // of the last round that added inliers
  int rounds = 0;       // rounds that added inliers
};

// Rounds of guided matching over all `tiles` and solving from the pose of the round before
// (pose_on_matches), while the inlier count grows. The result's pose is `start`'s own (not ok)
// when the first round finds too few inliers.
GuidedResult guided_rematch(const model::TrafficLocNet& net, const model::EncodedImage& image,
                            const std::vector<GuidedTile>& tiles, const Pose& start, const Intrinsics& K,
                            const NetworkCrop& crop, const PnpOptions& pnp, const GuidedOptions& options = {});

}  // namespace trafficloc::localize
