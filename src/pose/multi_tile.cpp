#include "trafficloc/pose/multi_tile.hpp"

#include <chrono>

#include "absolute_pose_estimator.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/pose/refine.hpp"

namespace trafficloc {

namespace {

// Tiles whose inliers the final solve takes (see FinalSolve).
std::vector<bool> tiles_for_final_solve(const std::vector<TileMatches>& tiles,
                                        const std::vector<PoseEstimate>& per_tile, const Intrinsics& K,
                                        double threshold, FinalSolve rule) {
  std::vector<bool> take(tiles.size(), false);
  for (std::size_t t = 0; t < tiles.size(); ++t) take[t] = per_tile[t].ok();
  if (rule == FinalSolve::all_tiles) return take;
  // The leader: most matches of all tiles within the threshold; ties to the most own inliers.
  // Its per-tile reprojection errors are kept for the agreement test below.
  std::size_t lead = tiles.size(), lead_support = 0;
  std::vector<std::vector<double>> lead_errors;
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    if (!per_tile[t].ok()) continue;
    std::size_t support = 0;
    std::vector<std::vector<double>> errors(tiles.size());
    for (std::size_t u = 0; u < tiles.size(); ++u) {
      errors[u] = reprojection_errors(tiles[u].pixels, tiles[u].points, K, per_tile[t].T_cam_world);
      for (double v : errors[u]) support += v < threshold;
    }
    if (lead == tiles.size() || support > lead_support ||
        (support == lead_support && per_tile[t].inlier_count() > per_tile[lead].inlier_count())) {
      lead = t;
      lead_support = support;
      lead_errors = std::move(errors);
    }
  }
  if (lead == tiles.size()) return take;  // no tile has a pose
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    if (!take[t] || t == lead) continue;
    std::size_t agree = 0;
    for (auto i : per_tile[t].inliers) agree += lead_errors[t][i] < threshold;
    take[t] = 2 * agree >= per_tile[t].inliers.size();
  }
  return take;
}

}  // namespace

MultiTileEstimate estimate_pose_multi_tile(const std::vector<TileMatches>& tiles, const Intrinsics& K,
                                           const PnpOptions& options, FinalSolve final_solve) {
  const auto t0 = std::chrono::steady_clock::now();
  TL_CHECK(!tiles.empty(), "estimate_pose_multi_tile: no tiles");
  MultiTileEstimate out;
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    PnpOptions po = options;
    po.seed = options.seed + t;
    out.per_tile.push_back(estimate_pose(tiles[t].pixels, tiles[t].points, K, po, tiles[t].quality));
  }
  const std::vector<bool> take =
      tiles_for_final_solve(tiles, out.per_tile, K, options.reprojection_threshold, final_solve);
  auto collect = [&](bool inliers_only) {
    out.overall_matches.clear();
    for (std::uint32_t t = 0; t < tiles.size(); ++t) {
      if (inliers_only) {
        if (!take[t]) continue;
        for (auto i : out.per_tile[t].inliers) out.overall_matches.push_back({t, i});
      } else {
        for (std::uint32_t i = 0; i < tiles[t].pixels.size(); ++i) out.overall_matches.push_back({t, i});
      }
    }
  };
  collect(true);
  if (out.overall_matches.size() < 4) collect(false);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  std::vector<float> quality;
  bool have_quality = true;
  for (const auto& m : out.overall_matches) {
    pixels.push_back(tiles[m.tile].pixels[m.match]);
    points.push_back(tiles[m.tile].points[m.match]);
    have_quality = have_quality && tiles[m.tile].quality.size() == tiles[m.tile].pixels.size();
    if (have_quality) quality.push_back(tiles[m.tile].quality[m.match]);
  }
  if (!have_quality) quality.clear();
  PnpOptions po = options;
  po.seed = options.seed + tiles.size();
  out.overall = estimate_pose(pixels, points, K, po, quality);
  for (auto i : out.overall.inliers) out.overall_inliers.push_back(out.overall_matches[i]);
  out.overall.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

MultiTileEstimate estimate_pose_multi_tile_unknown_focal(const std::vector<TileMatches>& tiles, int width, int height,
                                                         const FocalSearchOptions& options, FinalSolve final_solve) {
  const auto t0 = std::chrono::steady_clock::now();
  TL_CHECK(!tiles.empty(), "estimate_pose_multi_tile_unknown_focal: no tiles");
  std::vector<Eigen::Vector2d> all_pixels;
  std::vector<Eigen::Vector3d> all_points;
  for (const auto& t : tiles) {
    TL_CHECK(t.pixels.size() == t.points.size(), "estimate_pose_multi_tile_unknown_focal: size mismatch in a tile");
    all_pixels.insert(all_pixels.end(), t.pixels.begin(), t.pixels.end());
    all_points.insert(all_points.end(), t.points.begin(), t.points.end());
  }
  const FocalEstimate focal = estimate_pose_unknown_focal(all_pixels, all_points, width, height, options);
  if (!focal.pose.ok()) {
    MultiTileEstimate out;
    out.overall = focal.pose;
    out.focal_candidates = focal.candidates;
    return out;
  }
  MultiTileEstimate out = estimate_pose_multi_tile(tiles, focal.pose.K, options.pnp, final_solve);
  out.focal_candidates = focal.candidates;
  PoseEstimate& overall = out.overall;
  if (overall.ok() && overall.inliers.size() >= 6) {
    std::vector<Eigen::Vector2d> pixels;
    std::vector<Eigen::Vector3d> points;
    for (const auto& m : out.overall_matches) {
      pixels.push_back(tiles[m.tile].pixels[m.match]);
      points.push_back(tiles[m.tile].points[m.match]);
    }
    const RefineResult r =
        refine_pose_lm(pixels, points, overall.inliers, overall.K, overall.T_cam_world, {.refine_focal = true});
    const auto errors = reprojection_errors(pixels, points, r.K, r.T_cam_world);
    std::vector<std::uint32_t> inliers;
    for (std::uint32_t i = 0; i < errors.size(); ++i)
      if (errors[i] < options.pnp.reprojection_threshold) inliers.push_back(i);
    // Kept when it lowers the MSAC score, as in estimate_pose.
    const double th = options.pnp.reprojection_threshold;
    if (detail::msac_score(pixels, points, r.K, r.T_cam_world, th) <
        detail::msac_score(pixels, points, overall.K, overall.T_cam_world, th)) {
      overall.T_cam_world = r.T_cam_world;
      overall.K = r.K;
      overall.inliers = std::move(inliers);
      overall.reprojection = reprojection_stats(errors, overall.inliers);
      finalise_pose_fields(overall);
      out.overall_inliers.clear();
      for (auto i : overall.inliers) out.overall_inliers.push_back(out.overall_matches[i]);
    }
  }
  overall.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace trafficloc
