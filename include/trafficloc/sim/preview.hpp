#pragma once
// A picture per intersection that a person can check at a glance: a few camera images with the
// map projected onto them (visible points, coloured by depth) and a top view of the map with
// the camera positions and viewing directions.
#include <cstddef>

#include "trafficloc/io/dataset.hpp"
#include "trafficloc/io/image.hpp"

namespace trafficloc::sim {

struct PreviewOptions {
  std::size_t images = 4;       // camera images shown (spread over the intersection's images)
  int panel_width = 512;        // width of each camera panel
  int top_view_size = 576;      // pixels of the top view
  double visibility_margin = 0.5;  // m: a point is drawn when not behind the depth image by more
};

RgbImage preview_intersection(const io::Dataset& dataset, const io::IntersectionRecord& record,
                              const PreviewOptions& options = {});

}  // namespace trafficloc::sim
