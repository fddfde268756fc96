#include "trafficloc/geometry/tile_groups.hpp"

#include "trafficloc/geometry/fps.hpp"

namespace trafficloc {

TileGroups make_tile_groups(const std::vector<Eigen::Vector3f>& points, std::size_t centres,
                            std::size_t k, std::uint64_t seed) {
  TileGroups out;
  out.centre_indices = farthest_point_sampling(points, centres, seed);
  out.centres = gather_points(points, out.centre_indices);
  out.groups = group_by_nearest_centre(points, out.centres);
  out.k = k;
  out.centre_knn = knn_of_centres(out.centres, k);
  return out;
}

}  // namespace trafficloc
