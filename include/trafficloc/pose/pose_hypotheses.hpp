#pragma once
// More than the single best RANSAC model: the best pose of each distinct heading. The arms of
// an intersection look alike, so a camera's matches often support a wrong heading about as well
// as the right one; keeping the best model of each heading lets a later, denser check choose
// (localize/pose_score.hpp).
#include <Eigen/Core>
#include <vector>

#include "trafficloc/pose/pnp_ransac.hpp"

namespace trafficloc {

struct HypothesisOptions {
  int max_hypotheses = 4;                  // per solve, the best first
  double min_heading_separation_deg = 30;  // between any two hypotheses
};

// The LO-RANSAC of estimate_pose, recording every scored model by the heading of its optical
// axis; the best model of each heading (at least min_heading_separation_deg apart, best MSAC
// score first) is refined on its inliers like estimate_pose's result. Only ok poses (at least
// options.min_inliers inliers, admissible) are returned; the first is estimate_pose's own
// choice when it is ok. Throws as estimate_pose for bad input.
std::vector<PoseEstimate> estimate_pose_hypotheses(const std::vector<Eigen::Vector2d>& pixels,
                                                   const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                                                   const PnpOptions& options = {},
                                                   const HypothesisOptions& hypotheses = {});

// A given pose refined on a match set the way estimate_pose refines its RANSAC model (LM rounds
// on the inliers while the MSAC score drops, undone when it leaves options.admissible), with its
// inliers and reprojection errors: how a hypothesis from a subset of the matches is judged on
// all of them. ok when it keeps at least options.min_inliers inliers.
PoseEstimate pose_on_matches(const Pose& start, const std::vector<Eigen::Vector2d>& pixels,
                             const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                             const PnpOptions& options = {});

}  // namespace trafficloc
