#pragma once
// Voxel-grid downsampling: one point per occupied voxel of side `leaf` (metres), at the centroid
// of the voxel's points; intensity, when present, is averaged too. Voxels are aligned to the
// world origin, so the result does not depend on the cloud's extent. Large extents at small
// leaves are handled (the cloud is processed in voxel-aligned chunks).
#include "trafficloc/geometry/point_cloud.hpp"

namespace trafficloc {

// Throws trafficloc::Error when leaf is not a positive finite number.
PointCloud voxel_downsample(const PointCloud& cloud, float leaf);

}  // namespace trafficloc
