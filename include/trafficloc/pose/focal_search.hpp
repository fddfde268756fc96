#pragma once
// Pose with an unknown focal length, from the matches alone (the paper guessed the focal with
// DUSt3R, which is not available here). The principal point is taken as known (image centre by
// default) and pixels square (fx = fy):
//   1. run the robust PnP for focal candidates spanning a horizontal FOV range (log-spaced);
//   2. keep the best-supported candidates, refine rotation, translation and focal jointly on
//      their inliers with Levenberg-Marquardt, re-select inliers, repeat;
//   3. solve once more with the refined focal and report it with its support.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "trafficloc/pose/pnp_ransac.hpp"
#include "trafficloc/pose/pose_estimate.hpp"

namespace trafficloc {

struct FocalSearchOptions {
  double min_hfov_deg = 20.0;
  double max_hfov_deg = 120.0;
  int candidates = 24;         // focal candidates, log-spaced over the FOV range
  int candidate_iterations = 1000;  // RANSAC iterations per candidate (adaptive below)
  int refine_from_best = 2;    // how many of the best candidates are refined
  PnpOptions pnp;              // threshold, confidence, seed, final solve
};

struct FocalCandidate {
  double focal = 0;
  std::size_t inliers = 0;
};

struct FocalEstimate {
  PoseEstimate pose;  // pose.K / pose.focal hold the estimated focal
  std::size_t support = 0;  // inliers at the estimated focal
  std::vector<FocalCandidate> candidates;  // the search, in candidate order
};

// width, height: the image the pixels belong to. principal_point defaults to its centre.
// Throws trafficloc::Error for bad input (as estimate_pose) or a bad FOV range.
FocalEstimate estimate_pose_unknown_focal(const std::vector<Eigen::Vector2d>& pixels,
                                          const std::vector<Eigen::Vector3d>& points, int width,
                                          int height, const FocalSearchOptions& options = {},
                                          std::optional<Eigen::Vector2d> principal_point = {});

}  // namespace trafficloc
