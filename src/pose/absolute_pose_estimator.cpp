#include "absolute_pose_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "match_checks.hpp"
#include "trafficloc/pose/p3p.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"
#include "trafficloc/pose/refine.hpp"

namespace trafficloc::detail {
namespace {

// Squared reprojection error of point i, or `cap` (the truncation) behind the camera.
inline double error2(const Eigen::Vector2d& px, const Eigen::Vector3d& X, const Intrinsics& K,
                     const Pose& T, double cap) {
  const Eigen::Vector3d x = T.R * X + T.t;
  if (!(x.z() > 0)) return cap;
  const double du = K.fx * x.x() / x.z() + K.cx - px.x();
  const double dv = K.fy * x.y() / x.z() + K.cy - px.y();
  return du * du + dv * dv;
}

}  // namespace

double msac_score(const std::vector<Eigen::Vector2d>& pixels,
                  const std::vector<Eigen::Vector3d>& points, const Intrinsics& K, const Pose& T,
                  double threshold_px, std::size_t* inlier_count) {
  const double t2 = threshold_px * threshold_px;
  double total = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double e2 = error2(pixels[i], points[i], K, T, t2);
    if (e2 < t2) {
      ++count;
      total += e2;
    } else {
      total += t2;
    }
  }
  if (inlier_count) *inlier_count = count;
  return total;
}

AbsolutePoseEstimator::AbsolutePoseEstimator(const std::vector<Eigen::Vector2d>& pixels,
                                             const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                                             double threshold_px, std::function<bool(const Pose&)> admissible)
    : pixels_(pixels),
      points_(points),
      K_(K),
      threshold_(threshold_px),
      threshold2_(threshold_px * threshold_px),
      admissible_(std::move(admissible)) {
  bearings_.reserve(pixels.size());
  for (const auto& p : pixels)
    bearings_.emplace_back((p.x() - K.cx) / K.fx, (p.y() - K.cy) / K.fy, 1.0);
}

void AbsolutePoseEstimator::minimal_solve(const std::uint32_t* sample,
                                          std::vector<Pose>& models) const {
  const Eigen::Vector3d b[3] = {bearings_[sample[0]], bearings_[sample[1]], bearings_[sample[2]]};
  const Eigen::Vector3d X[3] = {points_[sample[0]], points_[sample[1]], points_[sample[2]]};
  solve_p3p(b, X, models);
  if (admissible_) std::erase_if(models, [&](const Pose& m) { return !admissible_(m); });
}

double AbsolutePoseEstimator::score(const Pose& model, std::size_t& inlier_count) const {
  return msac_score(pixels_, points_, K_, model, threshold_, &inlier_count);
}

std::vector<std::uint32_t> AbsolutePoseEstimator::inliers(const Pose& model) const {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3d x = model.R * points_[i] + model.t;
    if (x.z() <= 0) continue;
    const double du = K_.fx * x.x() / x.z() + K_.cx - pixels_[i].x();
    const double dv = K_.fy * x.y() / x.z() + K_.cy - pixels_[i].y();
    if (du * du + dv * dv < threshold2_) out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

int AbsolutePoseEstimator::polish(Pose& model, int max_rounds) const {
  const Pose start = model;
  std::size_t count = 0;
  double best = score(model, count);
  std::vector<std::uint32_t> in = inliers(model);
  int kept = 0;
  for (int round = 0; round < max_rounds && in.size() >= 6; ++round) {
    const RefineResult r = refine_pose_lm(pixels_, points_, in, K_, model);
    const double s = score(r.T_cam_world, count);
    if (!(s < best)) break;
    const bool settled = best - s < 1e-7 * best;  // the robust score has converged too
    model = r.T_cam_world;
    best = s;
    ++kept;
    if (settled) break;
    auto next = inliers(model);
    if (next == in) break;  // LM on the same set would return the same pose
    in = std::move(next);
  }
  if (!admissible(model)) {  // refined out of the admissible set: the start stands
    model = start;
    return 0;
  }
  return kept;
}

PoseEstimate AbsolutePoseEstimator::estimate(const Pose& model, int min_inliers) const {
  PoseEstimate e;
  e.K = K_;
  e.T_cam_world = model;
  e.inliers = inliers(model);
  e.reprojection = reprojection_stats(reprojection_errors(pixels_, points_, K_, model), e.inliers);
  if (e.inliers.size() < std::size_t(std::max(min_inliers, 4))) {
    e.status = PoseStatus::no_consensus;
    e.reason = std::to_string(e.inliers.size()) + " inliers, fewer than the minimum " + std::to_string(min_inliers);
  } else if (auto why = degeneracy(points_, &e.inliers); !why.empty()) {
    e.status = PoseStatus::degenerate;
    e.reason = "inliers: " + why;
  } else {
    e.status = PoseStatus::ok;
  }
  finalise_pose_fields(e);
  return e;
}

void AbsolutePoseEstimator::local_optimise(Pose& model) const {
  // From the minimal model: LM on its inliers, re-selection, until the inlier set is stable.
  polish(model, 10);
}

}  // namespace trafficloc::detail
