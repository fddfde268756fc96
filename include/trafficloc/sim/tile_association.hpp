#pragma once
// Which images see which map tile: an image is associated with a tile when more than
// `min_fraction` of the tile's points, projected with the image's pose, land inside the image
// (in front of the camera). Occlusion is not considered, as in the paper's protocol.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/point_cloud.hpp"
#include "trafficloc/geometry/tiling.hpp"

namespace trafficloc::sim {

struct TileImageLink {
  int image = 0;
  double fraction = 0;  // of the tile's (evaluated) points inside the image
};

struct AssociationOptions {
  double min_fraction = 0.3;
  // Tiles with more points are evaluated on an evenly strided subset of this size (the fraction
  // changes by well under a percent); 0 = all points.
  std::size_t max_points_per_tile = 8192;
};

// For each tile, the images associated with it (ascending image index).
std::vector<std::vector<TileImageLink>> associate_tiles_with_images(
    const PointCloud& map, const std::vector<Tile>& tiles, const std::vector<Intrinsics>& intrinsics,
    const std::vector<Pose>& T_cam_world, const AssociationOptions& options = {});

}  // namespace trafficloc::sim
