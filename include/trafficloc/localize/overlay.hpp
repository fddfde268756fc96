#pragma once
// Pictures to check a localization at a glance (like the paper's qualitative figures): the map
// projected into the image with the estimated pose, coloured by depth, above the image with its
// 2D-3D matches (inliers green with a line to where the pose puts their 3D point, outliers red).
#include "trafficloc/geometry/point_cloud.hpp"
#include "trafficloc/io/image.hpp"
#include "trafficloc/localize/localizer.hpp"

namespace trafficloc::localize {

RgbImage overlay_picture(const RgbImage& image, const PointCloud& map, const Localization& result);

}  // namespace trafficloc::localize
