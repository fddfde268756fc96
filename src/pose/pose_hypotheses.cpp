#include "trafficloc/pose/pose_hypotheses.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "absolute_pose_estimator.hpp"
#include "match_checks.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/pose/camera_prior.hpp"
#include "trafficloc/pose/ransac.hpp"

namespace trafficloc {

namespace {

double heading_gap(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

// The best-scored model of each heading bin (bins of half the separation, so the later greedy
// pick can still choose models exactly one separation apart).
struct HeadingPool {
  double bin_deg;
  std::map<int, std::pair<double, Pose>> best;  // bin -> (MSAC score, model)
  void operator()(const Pose& m, double score, std::size_t) {
    const int bin = int(std::floor((camera_attitude(m).heading_deg + 180.0) / bin_deg));
    auto it = best.find(bin);
    if (it == best.end() || score < it->second.first) best[bin] = {score, m};
  }
};

}  // namespace

PoseEstimate pose_on_matches(const Pose& start, const std::vector<Eigen::Vector2d>& pixels,
                             const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                             const PnpOptions& options) {
  detail::check_matches(pixels, points, K, "pose_on_matches");
  detail::AbsolutePoseEstimator estimator(pixels, points, K, options.reprojection_threshold, options.admissible);
  Pose pose = start;
  if (options.refine) estimator.polish(pose, 10);
  return estimator.estimate(pose, options.min_inliers);
}

std::vector<PoseEstimate> estimate_pose_hypotheses(const std::vector<Eigen::Vector2d>& pixels,
                                                   const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                                                   const PnpOptions& options, const HypothesisOptions& h) {
  TL_CHECK(h.max_hypotheses >= 1 && h.min_heading_separation_deg > 0 && h.min_heading_separation_deg <= 180,
           "estimate_pose_hypotheses: max_hypotheses must be >= 1 and the heading separation in (0, 180] deg");
  std::vector<PoseEstimate> out;
  const PoseEstimate first = estimate_pose(pixels, points, K, options);
  if (first.ok()) out.push_back(first);
  if (h.max_hypotheses == 1 || options.estimator != PnpEstimator::lo_ransac || !first.ok()) return out;

  // The same sampling again, observed (estimate_pose keeps only its best model).
  detail::AbsolutePoseEstimator estimator(pixels, points, K, options.reprojection_threshold, options.admissible);
  RansacOptions ro;
  ro.max_iterations = options.max_iterations;
  ro.confidence = options.confidence;
  ro.seed = options.seed;
  // At least a few hundred samples: the best model of a heading other than the winner's needs
  // samples of its own, even when the winner stops the adaptive loop early.
  ro.min_iterations = std::min(options.max_iterations, 500);
  HeadingPool pool{0.5 * h.min_heading_separation_deg, {}};
  ransac(estimator, ro, pool);

  std::vector<std::pair<double, Pose>> ranked;
  for (auto& [bin, entry] : pool.best) ranked.push_back(entry);
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<double> headings;
  for (const PoseEstimate& p : out) headings.push_back(camera_attitude(p.T_cam_world).heading_deg);
  auto separated = [&](double heading) {
    return std::all_of(headings.begin(), headings.end(),
                       [&](double o) { return heading_gap(o, heading) >= h.min_heading_separation_deg; });
  };
  for (auto& [score, model] : ranked) {
    if (int(out.size()) >= h.max_hypotheses) break;
    if (!separated(camera_attitude(model).heading_deg)) continue;
    Pose pose = model;
    if (options.refine) estimator.polish(pose, 10);
    const double heading = camera_attitude(pose).heading_deg;
    if (!separated(heading)) continue;  // the refinement turned it onto a kept heading
    PoseEstimate e = estimator.estimate(pose, options.min_inliers);
    e.ransac_iterations = first.ransac_iterations;
    if (!e.ok()) continue;
    headings.push_back(heading);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace trafficloc
