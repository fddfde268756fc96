#include "trafficloc/pose/focal_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "absolute_pose_estimator.hpp"
#include "match_checks.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/pose/refine.hpp"

namespace trafficloc {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

Intrinsics with_focal(int width, int height, const Eigen::Vector2d& pp, double f) {
  return {f, f, pp.x(), pp.y(), width, height};
}

// Inliers of a pose at the threshold.
std::vector<std::uint32_t> select_inliers(const std::vector<Eigen::Vector2d>& pixels,
                                          const std::vector<Eigen::Vector3d>& points,
                                          const Intrinsics& K, const Pose& T, double threshold) {
  const auto e = reprojection_errors(pixels, points, K, T);
  std::vector<std::uint32_t> in;
  for (std::size_t i = 0; i < e.size(); ++i)
    if (e[i] < threshold) in.push_back(static_cast<std::uint32_t>(i));
  return in;
}

struct Refined {
  Pose T;
  Intrinsics K;
  std::vector<std::uint32_t> inliers;
  double score = 0;  // MSAC, as RANSAC ranks models
};

Refined scored(const std::vector<Eigen::Vector2d>& pixels,
               const std::vector<Eigen::Vector3d>& points, const Pose& T, const Intrinsics& K,
               double threshold) {
  return {T, K, select_inliers(pixels, points, K, T, threshold),
          detail::msac_score(pixels, points, K, T, threshold)};
}

// Alternate joint (pose, focal) LM to convergence on the inliers and inlier re-selection; a
// round is kept when it lowers the MSAC score, even with a few fewer inliers.
Refined refine_with_focal(const std::vector<Eigen::Vector2d>& pixels,
                          const std::vector<Eigen::Vector3d>& points, Refined r,
                          double threshold) {
  for (int round = 0; round < 10 && r.inliers.size() >= 6; ++round) {
    const auto lm = refine_pose_lm(pixels, points, r.inliers, r.K, r.T, {.refine_focal = true});
    Refined next = scored(pixels, points, lm.T_cam_world, lm.K, threshold);
    if (!(next.score < r.score)) break;
    const bool same = next.inliers == r.inliers;
    r = std::move(next);
    if (same) break;
  }
  return r;
}

}  // namespace

FocalEstimate estimate_pose_unknown_focal(const std::vector<Eigen::Vector2d>& pixels,
                                          const std::vector<Eigen::Vector3d>& points, int width,
                                          int height, const FocalSearchOptions& options,
                                          std::optional<Eigen::Vector2d> principal_point) {
  const auto t0 = std::chrono::steady_clock::now();
  TL_CHECK(width > 0 && height > 0, "estimate_pose_unknown_focal: image size " << width << "x"
                                                                               << height);
  TL_CHECK(options.min_hfov_deg > 0 && options.min_hfov_deg < options.max_hfov_deg &&
               options.max_hfov_deg < 180 && options.candidates >= 2,
           "estimate_pose_unknown_focal: bad FOV range [" << options.min_hfov_deg << ", "
                                                          << options.max_hfov_deg << "] deg");
  const Eigen::Vector2d pp =
      principal_point.value_or(Eigen::Vector2d(0.5 * (width - 1), 0.5 * (height - 1)));
  detail::check_matches(pixels, points, with_focal(width, height, pp, 1.0),
                        "estimate_pose_unknown_focal");
  FocalEstimate out;
  const double threshold = options.pnp.reprojection_threshold;

  // Log-spaced focal candidates from the widest to the narrowest field of view.
  const double f_short = 0.5 * width / std::tan(0.5 * options.max_hfov_deg * kDegToRad);
  const double f_long = 0.5 * width / std::tan(0.5 * options.min_hfov_deg * kDegToRad);
  std::vector<PoseEstimate> solves;
  for (int c = 0; c < options.candidates; ++c) {
    const double f =
        f_short * std::pow(f_long / f_short, double(c) / double(options.candidates - 1));
    PnpOptions po = options.pnp;
    po.max_iterations = options.candidate_iterations;
    po.refine = false;
    po.seed = options.pnp.seed + std::uint64_t(c);
    PoseEstimate e = estimate_pose(pixels, points, with_focal(width, height, pp, f), po);
    if (e.status == PoseStatus::too_few_matches || e.status == PoseStatus::degenerate) {
      out.pose = e;  // the same for every focal: report it
      out.pose.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return out;
    }
    out.candidates.push_back({f, e.ok() ? e.inliers.size() : 0});
    solves.push_back(std::move(e));
  }

  std::vector<int> order(solves.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return out.candidates[a].inliers > out.candidates[b].inliers;
  });
  std::optional<Refined> best;
  for (int k = 0; k < std::min<int>(options.refine_from_best, int(order.size())); ++k) {
    const PoseEstimate& e = solves[order[k]];
    if (!e.ok()) continue;
    Refined r = refine_with_focal(pixels, points, scored(pixels, points, e.T_cam_world, e.K, threshold),
                                  threshold);
    if (!best || r.score < best->score) best = std::move(r);
  }
  if (!best) {
    out.pose = solves[order[0]];
    out.pose.status = PoseStatus::no_consensus;
    out.pose.reason = "no focal candidate between " + std::to_string(options.min_hfov_deg) +
                      " and " + std::to_string(options.max_hfov_deg) +
                      " deg FOV gave a pose";
    out.pose.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }

  // Final robust solve at the refined focal, then one more joint refinement.
  PoseEstimate final_pose = estimate_pose(pixels, points, best->K, options.pnp);
  if (final_pose.ok()) {
    Refined r = refine_with_focal(pixels, points,
                                  scored(pixels, points, final_pose.T_cam_world, best->K, threshold),
                                  threshold);
    if (r.score < best->score) best = std::move(r);
  }
  PoseEstimate& p = out.pose;
  p.status = PoseStatus::ok;
  p.reason.clear();
  p.T_cam_world = best->T;
  p.K = best->K;
  p.inliers = best->inliers;
  p.reprojection = reprojection_stats(reprojection_errors(pixels, points, p.K, p.T_cam_world),
                                      p.inliers);
  p.ransac_iterations = final_pose.ransac_iterations;
  if (p.inliers.size() < std::size_t(std::max(options.pnp.min_inliers, 5))) {
    p.status = PoseStatus::no_consensus;
    p.reason = std::to_string(p.inliers.size()) + " inliers after the focal refinement";
  }
  // The refinement may walk the focal out of the range searched: such a focal is not an estimate.
  const double hfov_deg = 2 * std::atan(0.5 * width / p.K.fx) / kDegToRad;
  if (!(std::isfinite(p.K.fx) && p.K.fx > 0 && hfov_deg >= options.min_hfov_deg && hfov_deg <= options.max_hfov_deg)) {
    p.status = PoseStatus::no_consensus;
    p.reason = "the refined focal " + std::to_string(p.K.fx) + " px (" + std::to_string(hfov_deg) +
               " deg field of view) lies outside the searched " + std::to_string(options.min_hfov_deg) + "-" +
               std::to_string(options.max_hfov_deg) + " deg";
  }
  finalise_pose_fields(p);
  out.support = p.inliers.size();
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace trafficloc
