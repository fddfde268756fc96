#pragma once
// Absolute pose from 2D-3D matches with known intrinsics: robust estimation followed by a
// Levenberg-Marquardt refinement on the inliers (paper Sec. 4.5).
//
// Two robust estimators are available:
//   - opencv_epnp: OpenCV's solvePnPRansac with the EPnP solver (5-point samples), the
//     paper's EPnP-RANSAC;
//   - lo_ransac (default): the project's LO-RANSAC loop (pose/ransac.hpp) with 3-point samples
//     (Grunert's P3P, pose/p3p.hpp) and a local optimisation (LM on the inliers) whenever a
//     model with more support is found. Needing 3 instead of 5 inliers per sample keeps it
//     usable at 90 % outliers, where 5-point sampling needs ~10^5-10^6 iterations.
// Both end with Levenberg-Marquardt to convergence on the inliers (refine.hpp) and re-selection
// of the inliers at the threshold, repeated while the inlier set changes; a round is kept when it
// lowers the MSAC score (the truncated squared reprojection error RANSAC ranks models by), even
// if it keeps a few fewer inliers than the round before.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/pose/pose_estimate.hpp"

namespace trafficloc {

enum class PnpEstimator { lo_ransac, opencv_epnp };

struct PnpOptions {
  // Inlier threshold on the reprojection error, in pixels of the image K belongs to (the
  // full-resolution image). The authors' code uses 48 px at 1920x1080 with noisy matches.
  double reprojection_threshold = 8.0;
  int max_iterations = 10000;  // RANSAC iterations at most (adaptive below that)
  double confidence = 0.999;   // stop when a better model is this unlikely to be missed
  int min_inliers = 6;         // fewer inliers than this is a failure (no_consensus)
  bool refine = true;          // Levenberg-Marquardt on the inliers
  PnpEstimator estimator = PnpEstimator::lo_ransac;
  std::uint64_t seed = 0;
  // When set, a pose it rejects is never a hypothesis: minimal solutions are dropped before
  // they are scored and a refinement that leaves the admissible set is undone (the camera prior
  // of a roadside camera, camera_prior.hpp). lo_ransac only.
  std::function<bool(const Pose&)> admissible = {};
};

// pixels[i] (u, v) in K's image matches points[i] in the world. Throws trafficloc::Error for
// mismatched sizes, non-finite values or invalid K; returns a failed status (with a reason) for
// too few matches, degenerate geometry or no consensus. `quality` (optional, one per match,
// higher = more trusted, e.g. the network's match confidence) makes the LO-RANSAC sample
// PROSAC-style, the most trusted matches first.
PoseEstimate estimate_pose(const std::vector<Eigen::Vector2d>& pixels,
                           const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                           const PnpOptions& options = {}, std::span<const float> quality = {});

// Reprojection errors (pixels) of every match under a pose; infinity for points behind the
// camera.
std::vector<double> reprojection_errors(const std::vector<Eigen::Vector2d>& pixels,
                                        const std::vector<Eigen::Vector3d>& points,
                                        const Intrinsics& K, const Pose& T_cam_world);

ReprojectionStats reprojection_stats(const std::vector<double>& errors,
                                     const std::vector<std::uint32_t>& subset);

}  // namespace trafficloc
