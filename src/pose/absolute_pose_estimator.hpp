#pragma once
// The RANSAC estimator of an absolute pose with known intrinsics: P3P minimal solutions (p3p.hpp),
// MSAC scoring on the reprojection error, and Levenberg-Marquardt on the inliers as the local
// optimisation (polish(), also the final refinement of estimate_pose).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/pose/pose_estimate.hpp"

namespace trafficloc::detail {

class AbsolutePoseEstimator {
 public:
  using Model = Pose;
  static constexpr int kSampleSize = 3;

  AbsolutePoseEstimator(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
                        const Intrinsics& K, double threshold_px, std::function<bool(const Pose&)> admissible = {});

  std::size_t num_data() const { return points_.size(); }
  void minimal_solve(const std::uint32_t* sample, std::vector<Pose>& models) const;
  double score(const Pose& model, std::size_t& inlier_count) const;
  void local_optimise(Pose& model) const;
  bool admissible(const Pose& model) const { return !admissible_ || admissible_(model); }

  std::vector<std::uint32_t> inliers(const Pose& model) const;
  // The model as a result on these matches: inliers, their reprojection errors and the status
  // (ok; no_consensus below max(min_inliers, 4) inliers; degenerate inliers).
  PoseEstimate estimate(const Pose& model, int min_inliers) const;

  // Rounds of LM to convergence on the model's inliers followed by re-selection of the inliers,
  // each round kept only when it lowers the MSAC score (the score RANSAC ranks models by, so a
  // round that trades a few inliers for a better fit is kept); stops when a round changes
  // nothing, does not lower the score, lowers it by less than 1e-7 of it, or after
  // `max_rounds`. A result outside the admissible set is undone (the model stays as given).
  // Returns the rounds kept.
  int polish(Pose& model, int max_rounds) const;

 private:
  const std::vector<Eigen::Vector2d>& pixels_;
  const std::vector<Eigen::Vector3d>& points_;
  Intrinsics K_;
  double threshold_, threshold2_;
  std::vector<Eigen::Vector3d> bearings_;  // K^-1 (u, v, 1), for the minimal solver
  std::function<bool(const Pose&)> admissible_;  // empty: every pose
};

// MSAC score of a pose on matches: the sum over matches of min(e^2, threshold^2), e the
// reprojection error in pixels (a point behind the camera costs threshold^2). Lower is better;
// `inlier_count` (if given) gets the number of matches with e < threshold.
double msac_score(const std::vector<Eigen::Vector2d>& pixels,
                  const std::vector<Eigen::Vector3d>& points, const Intrinsics& K, const Pose& T,
                  double threshold_px, std::size_t* inlier_count = nullptr);

}  // namespace trafficloc::detail
