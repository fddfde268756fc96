#include "trafficloc/localize/hypotheses.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace trafficloc::localize {

bool poses_within(const PoseEstimate& a, const PoseEstimate& b, double degrees, double metres) {
  const Eigen::Matrix3d d = a.T_cam_world.R * b.T_cam_world.R.transpose();
  const double angle = std::acos(std::clamp(0.5 * (d.trace() - 1), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  return angle < degrees && (a.centre - b.centre).norm() < metres;
}

std::vector<PoseHypothesis> pose_hypotheses(const MultiTileEstimate& est, const std::vector<TileMatches>& used,
                                            const std::vector<int>& used_tiles, const TileMatches& all,
                                            const Intrinsics& K, const PnpOptions& pnp, const HypothesisOptions& h,
                                            const HypothesisScore& score) {
  std::vector<std::pair<Pose, std::string>> starts{{est.overall.T_cam_world, "final solve"}};
  auto add = [&](const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
                 std::uint64_t seed, const std::string& name) {
    PnpOptions po = pnp;
    po.seed = seed;
    const std::vector<PoseEstimate> found = estimate_pose_hypotheses(pixels, points, K, po, h);
    for (std::size_t k = 0; k < found.size(); ++k)
      starts.push_back({found[k].T_cam_world, k ? name + " heading " + std::to_string(k) : name});
  };
  for (std::size_t i = 0; i < used.size(); ++i)
    add(used[i].pixels, used[i].points, pnp.seed + i, "tile " + std::to_string(used_tiles[i]));
  if (used.size() > 1) add(all.pixels, all.points, pnp.seed + used.size() + 1, "all matches");

  std::vector<PoseHypothesis> out;
  for (const auto& [T, source] : starts) {
    PoseEstimate e = pose_on_matches(T, all.pixels, all.points, K, pnp);
    if (!e.ok()) continue;
    const bool duplicate = std::any_of(out.begin(), out.end(),
                                       [&](const PoseHypothesis& o) { return poses_within(o.pose, e, 1.0, 0.25); });
    if (duplicate) continue;
    e.ransac_iterations = est.overall.ransac_iterations;
    const PoseScore s = score(e.T_cam_world, int(e.inlier_count()));
    out.push_back({std::move(e), s, source});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const PoseHypothesis& a, const PoseHypothesis& b) { return a.score.total > b.score.total; });
  return out;
}

double score_margin(const std::vector<PoseHypothesis>& sorted) {
  if (sorted.empty()) return 0;
  for (std::size_t k = 1; k < sorted.size(); ++k)
    if (!poses_within(sorted[k].pose, sorted.front().pose, 10.0, 5.0))
      return sorted.front().score.total - sorted[k].score.total;
  return sorted.front().score.total;
}

}  // namespace trafficloc::localize
