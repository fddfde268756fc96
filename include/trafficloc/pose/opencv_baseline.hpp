#pragma once
// OpenCV's solvePnPRansac called with its defaults (100 iterations, 8 px, confidence 0.99,
// SOLVEPNP_ITERATIVE), no further refinement: the baseline the benchmark compares against.
#include <Eigen/Core>
#include <vector>

#include "trafficloc/pose/pose_estimate.hpp"

namespace trafficloc {

PoseEstimate estimate_pose_opencv_defaults(const std::vector<Eigen::Vector2d>& pixels,
                                           const std::vector<Eigen::Vector3d>& points,
                                           const Intrinsics& K, std::uint64_t seed = 0);

}  // namespace trafficloc
