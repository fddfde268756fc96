#include "trafficloc/pose/multi_tile.hpp"

#include <chrono>

#include "absolute_pose_estimator.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/pose/refine.hpp"

namespace trafficloc {

MultiTileEstimate estimate_pose_multi_tile(const std::vector<TileMatches>& tiles,
                                           const Intrinsics& K, const PnpOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  TL_CHECK(!tiles.empty(), "estimate_pose_multi_tile: no tiles");
  MultiTileEstimate out;
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    PnpOptions po = options;
    po.seed = options.seed + t;
    out.per_tile.push_back(estimate_pose(tiles[t].pixels, tiles[t].points, K, po));
  }
  auto collect = [&](bool inliers_only) {
    out.overall_matches.clear();
    for (std::uint32_t t = 0; t < tiles.size(); ++t) {
      if (inliers_only) {
        if (!out.per_tile[t].ok()) continue;
        for (auto i : out.per_tile[t].inliers) out.overall_matches.push_back({t, i});
      } else {
        for (std::uint32_t i = 0; i < tiles[t].pixels.size(); ++i)
          out.overall_matches.push_back({t, i});
      }
    }
  };
  collect(true);
  if (out.overall_matches.size() < 4) collect(false);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  for (const auto& m : out.overall_matches) {
    pixels.push_back(tiles[m.tile].pixels[m.match]);
    points.push_back(tiles[m.tile].points[m.match]);
  }
  PnpOptions po = options;
  po.seed = options.seed + tiles.size();
  out.overall = estimate_pose(pixels, points, K, po);
  for (auto i : out.overall.inliers) out.overall_inliers.push_back(out.overall_matches[i]);
  out.overall.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

MultiTileEstimate estimate_pose_multi_tile_unknown_focal(const std::vector<TileMatches>& tiles,
                                                         int width, int height,
                                                         const FocalSearchOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  TL_CHECK(!tiles.empty(), "estimate_pose_multi_tile_unknown_focal: no tiles");
  std::vector<Eigen::Vector2d> all_pixels;
  std::vector<Eigen::Vector3d> all_points;
  for (const auto& t : tiles) {
    TL_CHECK(t.pixels.size() == t.points.size(),
             "estimate_pose_multi_tile_unknown_focal: size mismatch in a tile");
    all_pixels.insert(all_pixels.end(), t.pixels.begin(), t.pixels.end());
    all_points.insert(all_points.end(), t.points.begin(), t.points.end());
  }
  const FocalEstimate focal =
      estimate_pose_unknown_focal(all_pixels, all_points, width, height, options);
  if (!focal.pose.ok()) {
    MultiTileEstimate out;
    out.overall = focal.pose;
    return out;
  }
  MultiTileEstimate out = estimate_pose_multi_tile(tiles, focal.pose.K, options.pnp);
  PoseEstimate& overall = out.overall;
  if (overall.ok() && overall.inliers.size() >= 6) {
    std::vector<Eigen::Vector2d> pixels;
    std::vector<Eigen::Vector3d> points;
    for (const auto& m : out.overall_matches) {
      pixels.push_back(tiles[m.tile].pixels[m.match]);
      points.push_back(tiles[m.tile].points[m.match]);
    }
    const RefineResult r = refine_pose_lm(pixels, points, overall.inliers, overall.K,
                                          overall.T_cam_world, {.refine_focal = true});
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
