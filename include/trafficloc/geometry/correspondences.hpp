#pragma once
// Ground-truth 2D-3D correspondences for training: which group centres the camera sees, and
// for each its coarse patch and its fine pixel.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/patch_grid.hpp"
#include "trafficloc/geometry/projection.hpp"

namespace trafficloc {

struct CorrespondenceOptions {
  int stride = 16;      // coarse patch stride (pixels of K's image)
  int fine_stride = 2;  // the fine feature map is 1/fine_stride of K's image
  ProjectionOptions projection;
  double depth_margin = 3.0;  // m, for the depth-map visibility test
  DepthTest depth_test = DepthTest::not_occluded;
};

struct GroupCorrespondence {
  std::uint32_t group = 0;       // index of the centre
  Eigen::Vector2d pixel;         // projection in K's image
  double depth = 0;              // m
  Eigen::Vector2i patch;         // (col, row) in the coarse grid
  int patch_index = 0;           // row * cols + col
  Eigen::Vector2d fine_pixel;    // position on the fine map: (u + 0.5) / fine_stride - 0.5
};

// Visible centres only: in the frustum and, when a depth map is given, not hidden behind it.
// Throws trafficloc::Error for invalid K or strides.
std::vector<GroupCorrespondence> group_correspondences(
    const std::vector<Eigen::Vector3f>& centres_world, const Intrinsics& K,
    const Pose& T_cam_world, const CorrespondenceOptions& options = {},
    const DepthMap* depth_map = nullptr);

}  // namespace trafficloc
