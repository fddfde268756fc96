#pragma once
// A point cloud in memory: xyz in metres and an optional intensity per point.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace trafficloc {

struct PointCloud {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> intensity;  // empty, or one value per point

  std::size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }
  bool has_intensity() const { return !intensity.empty(); }
};

}  // namespace trafficloc
