#pragma once
// A dense score for a pose hypothesis from the network's own outputs, beyond the sparse inliers:
// seen from the right pose, the groups the network finds in the camera's frustum are the ones
// the pose puts in the image, and each of them lands on a patch the network finds similar. A
// wrong arm of the intersection puts other groups in the image, on patches they do not match.
#include <Eigen/Core>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/patch_grid.hpp"

namespace trafficloc::localize {

// What the network said about one tile, in the world frame.
struct TileEvidence {
  std::vector<Eigen::Vector3d> centres;  // per group
  std::vector<float> in_frustum;         // per group: in-frustum probability
  std::vector<float> patch_probability;  // groups x patches: softmax over patches of the coarse similarity
};

struct PoseScoreOptions {
  double frustum_weight = 0.0;  // weight of the in-frustum term against the similarity term
  int neighbourhood = 1;        // patches around the projected one whose probabilities count (1: 3x3)
  double min_depth = 0.5;       // m in front of the camera
};

struct PoseScore {
  double total = 0;
  double similarity = 0;  // sum over the groups the pose puts in the image of the coarse probability there
  double weighted_similarity = 0;  // the same, each group weighted by its in-frustum probability
  // The groups the network finds in the frustum that the pose leaves out of the image: the sum
  // of log(1 - p) over them (one-sided: a group the pose puts in the image may be hidden behind
  // a facade, which the network's probability already counts).
  double frustum = 0;
  double coverage = 0;  // share of the in-frustum probability mass the pose puts in the image
  int groups_in_image = 0;
  int inliers = 0;  // the pose's inliers among the network's matches (given by the caller)
};

// K_net: the intrinsics of the network's input image (the patch grid's image). total = the
// mean coarse probability per group in the image times the inliers (+ frustum_weight frustum):
// inliers counted as far as the dense evidence agrees with the pose. On val it chose better than
// the inliers, the similarity or their sum (docs/accuracy.md).
PoseScore score_pose(const std::vector<TileEvidence>& tiles, const Pose& T_cam_world, const Intrinsics& K_net,
                     const PatchGrid& grid, const PoseScoreOptions& options = {}, int inliers = 0);

}  // namespace trafficloc::localize
