#pragma once
// The RANSAC estimator of an absolute pose with known intrinsics: P3P minimal solutions (p3p.hpp),
// MSAC scoring on the reprojection error, and Levenberg-Marquardt on the inliers as the local
// optimisation.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc::detail {

class AbsolutePoseEstimator {
 public:
  using Model = Pose;
  static constexpr int kSampleSize = 3;

  AbsolutePoseEstimator(const std::vector<Eigen::Vector2d>& pixels,
                        const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                        double threshold_px);

  std::size_t num_data() const { return points_.size(); }
  void minimal_solve(const std::uint32_t* sample, std::vector<Pose>& models) const;
  double score(const Pose& model, std::size_t& inlier_count) const;
  void local_optimise(Pose& model) const;

  std::vector<std::uint32_t> inliers(const Pose& model) const;

 private:
  const std::vector<Eigen::Vector2d>& pixels_;
  const std::vector<Eigen::Vector3d>& points_;
  Intrinsics K_;
  double threshold2_;
  std::vector<Eigen::Vector3d> bearings_;  // K^-1 (u, v, 1), for the minimal solver
};

// solvePnPRefineLM from `pose` on a subset (>= 4 matches).
void refine_lm_opencv(const std::vector<Eigen::Vector2d>& pixels,
                      const std::vector<Eigen::Vector3d>& points,
                      const std::vector<std::uint32_t>& subset, const Intrinsics& K, Pose& pose);

}  // namespace trafficloc::detail
