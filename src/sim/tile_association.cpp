#include "trafficloc/sim/tile_association.hpp"

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/projection.hpp"

namespace trafficloc::sim {

std::vector<std::vector<TileImageLink>> associate_tiles_with_images(
    const PointCloud& map, const std::vector<Tile>& tiles, const std::vector<Intrinsics>& intrinsics,
    const std::vector<Pose>& T_cam_world, const AssociationOptions& options) {
  TL_CHECK(intrinsics.size() == T_cam_world.size(),
           "tile association: " << intrinsics.size() << " intrinsics for " << T_cam_world.size() << " poses");
  TL_CHECK(options.min_fraction >= 0 && options.min_fraction < 1, "tile association: bad min_fraction");
  std::vector<std::vector<TileImageLink>> links(tiles.size());
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    const auto& idx = tiles[t].indices;
    if (idx.empty()) continue;
    std::vector<Eigen::Vector3f> pts;
    const std::size_t n = options.max_points_per_tile == 0 ? idx.size()
                                                            : std::min(idx.size(), options.max_points_per_tile);
    pts.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = idx.size() == n ? k : (k * idx.size()) / n;
      TL_CHECK(idx[i] < map.size(), "tile " << t << " has a point index beyond the map");
      pts.push_back(map.xyz[idx[i]]);
    }
    for (std::size_t im = 0; im < intrinsics.size(); ++im) {
      const auto projected = project_points(pts, intrinsics[im], T_cam_world[im]);
      std::size_t inside = 0;
      for (const auto& p : projected) inside += p.in_frustum;
      const double fraction = double(inside) / double(pts.size());
      if (fraction > options.min_fraction) links[t].push_back({int(im), fraction});
    }
  }
  return links;
}

}  // namespace trafficloc::sim
