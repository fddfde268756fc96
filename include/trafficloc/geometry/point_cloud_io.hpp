#pragma once
// Reading and writing point clouds: PCD (ascii and binary) and PLY, fields x y z and optional
// intensity. The format follows the file extension (.pcd or .ply, case-insensitive).
#include <cstddef>
#include <string>

#include "trafficloc/geometry/point_cloud.hpp"

namespace trafficloc {

struct PointCloudReadOptions {
  // false: a point with a NaN/inf coordinate is an error. true: such points are dropped.
  bool drop_non_finite = false;
};

struct PointCloudReadReport {
  std::size_t points_in_file = 0;
  std::size_t dropped_non_finite = 0;
};

// Throws trafficloc::Error for a missing or unreadable file, an unknown extension, a file
// without x/y/z fields, one with no points, or (unless dropped) non-finite coordinates.
PointCloud read_point_cloud(const std::string& path);
PointCloud read_point_cloud(const std::string& path, const PointCloudReadOptions& options,
                            PointCloudReadReport* report = nullptr);

// Writes xyz and, when present, intensity. Throws trafficloc::Error for an empty cloud, an
// intensity array of the wrong length, an unknown extension or a failed write.
void write_point_cloud(const std::string& path, const PointCloud& cloud, bool binary = true);

}  // namespace trafficloc
