#include "trafficloc/model/network_input.hpp"

#include <cmath>

#include "trafficloc/geometry/tile_groups.hpp"

namespace trafficloc::model {

ImageWindow network_window(int width, int height, const ModelConfig& c) {
  const double aspect = double(c.image_width) / c.image_height;
  ImageWindow win{0, 0, width, int(std::lround(width / aspect))};
  if (win.h > height) win = {0, 0, int(std::lround(height * aspect)), height};
  win.x0 = (width - win.w) / 2;
  win.y0 = (height - win.h) / 2;
  return win;
}

PreparedTile prepare_tile(const ModelConfig& config, const PointCloud& map, const Tile& tile, std::uint64_t seed) {
  PreparedTile t;
  t.normalisation = tile_normalisation(tile, NormalisedRange::minus_one_to_one);
  const auto indices = sample_tile_points(tile, std::size_t(config.points), seed);
  t.input.points = normalise_points(map, indices, t.normalisation);
  t.input.groups = make_tile_groups(t.input.points, std::size_t(config.groups), std::size_t(config.knn), seed + 1);
  return t;
}

}  // namespace trafficloc::model
