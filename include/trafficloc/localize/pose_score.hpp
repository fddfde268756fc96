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
  double frustum_weight = 0.1;  // weight of the in-frustum log-likelihood against the similarity term
  int neighbourhood = 1;        // patches around the projected one whose probabilities count (1: 3x3)
  double min_depth = 0.5;       // m in front of the camera
};

struct PoseScore {
  double total = 0;
  double similarity = 0;  // sum over the groups the pose puts in the image of the coarse probability there
  double frustum = 0;     // log-likelihood of the in-frustum probabilities given the groups the pose puts in the image
  int groups_in_image = 0;
};

// K_net: the intrinsics of the network's input image (the patch grid's image).
PoseScore score_pose(const std::vector<TileEvidence>& tiles, const Pose& T_cam_world, const Intrinsics& K_net,
                     const PatchGrid& grid, const PoseScoreOptions& options = {});

}  // namespace trafficloc::localize
