#include "trafficloc/pose/multi_tile.hpp"

#include <chrono>

#include "trafficloc/core/error.hpp"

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

}  // namespace trafficloc
