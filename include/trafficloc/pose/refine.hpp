#pragma once
// Levenberg-Marquardt refinement of a pose, and optionally of the focal length, on a set of
// matches: minimises the sum of squared reprojection errors (pixels). With the focal free, fx
// and fy are scaled by the same factor and the principal point stays fixed.
//
// It iterates to convergence: it stops when an accepted step lowers the cost by less than
// `relative_cost_tolerance` of it, when the step is shorter than `step_tolerance` (radians for
// the rotation and the log focal, and relative to 1 + |t| for the translation), when no
// damping gives a lower cost, or after `max_iterations` (the cap; `converged` is false then).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc {

struct RefineOptions {
  int max_iterations = 100;
  bool refine_focal = false;
  double relative_cost_tolerance = 1e-10;
  double step_tolerance = 1e-10;
};

struct RefineResult {
  Pose T_cam_world;
  Intrinsics K;
  double initial_rms = 0, final_rms = 0;  // pixels, over the subset
  int iterations = 0;
  bool converged = false;  // stopped by a tolerance, not by the iteration cap
};

// Throws trafficloc::Error when the subset has fewer than 4 matches (5 with the focal free)
// or an index is out of range.
RefineResult refine_pose_lm(const std::vector<Eigen::Vector2d>& pixels,
                            const std::vector<Eigen::Vector3d>& points,
                            const std::vector<std::uint32_t>& subset, const Intrinsics& K,
                            const Pose& T_cam_world, const RefineOptions& options = {});

}  // namespace trafficloc
