#pragma once
// What the network is given, prepared from the user's data: the window of a camera image that
// is resized to the network's input, and a map tile sampled, normalised and grouped. Shared by
// training and localization (localization needs nothing of the training code).
#include <cstdint>

#include "trafficloc/geometry/point_cloud.hpp"
#include "trafficloc/geometry/tiling.hpp"
#include "trafficloc/model/config.hpp"
#include "trafficloc/model/point_encoder.hpp"

namespace trafficloc::model {

// The centred window of the network's aspect ratio inside a width x height image (the crop
// that is resized to the network's input).
struct ImageWindow {
  int x0 = 0, y0 = 0, w = 0, h = 0;
};
ImageWindow network_window(int width, int height, const ModelConfig& config);

// The network's view of a tile without any pose: N sampled points normalised and grouped,
// and the normalisation that maps the centres back to the world.
struct PreparedTile {
  TileInput input;
  TileNormalisation normalisation;
};
PreparedTile prepare_tile(const ModelConfig& config, const PointCloud& map, const Tile& tile, std::uint64_t seed);

}  // namespace trafficloc::model
