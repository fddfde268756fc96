#pragma once
// The voxel grid that thins the accumulated LiDAR scans into the map: one point per occupied
// voxel of side `leaf`, at the centroid of its points, intensity averaged; voxels aligned to the
// world origin. Same result as trafficloc::voxel_downsample (PCL's VoxelGrid), computed without
// PCL: PCL's filters allocate Eigen-aligned memory inside the Debian library, which is unsafe in
// a binary whose other code is built for a wider SIMD alignment than that library. Points come
// out sorted by voxel (z fastest), so the map does not depend on the scan order's details.
#include "trafficloc/geometry/point_cloud.hpp"

namespace trafficloc::sim {

// Throws trafficloc::Error for a leaf that is not positive or points too far from the origin.
PointCloud voxel_grid_centroids(const PointCloud& cloud, float leaf);

}  // namespace trafficloc::sim
