#include "trafficloc/sim/map_voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "trafficloc/core/error.hpp"

namespace trafficloc::sim {

PointCloud voxel_grid_centroids(const PointCloud& cloud, float leaf) {
  TL_CHECK(std::isfinite(leaf) && leaf > 0.f, "voxel grid: the leaf size must be positive, got " << leaf);
  TL_CHECK(!cloud.has_intensity() || cloud.intensity.size() == cloud.size(),
           "voxel grid: " << cloud.intensity.size() << " intensities for " << cloud.size() << " points");
  constexpr std::int64_t kBias = 1 << 20;  // voxel indices in [-2^20, 2^20) pack into 21 bits each
  const float inverse = 1.0f / leaf;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.xyz[i];
    if (!p.allFinite()) continue;
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      // The same voxel index as PCL's VoxelGrid: floor(p * (1 / leaf)) in float.
      const std::int64_t v = static_cast<std::int64_t>(std::floor(p[a] * inverse));
      TL_CHECK(v >= -kBias && v < kBias, "voxel grid: point " << i << " is too far from the origin for leaf " << leaf);
      key = (key << 21) | static_cast<std::uint64_t>(v + kBias);
    }
    keyed.emplace_back(key, static_cast<std::uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  PointCloud out;
  for (std::size_t b = 0; b < keyed.size();) {
    std::size_t e = b;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double intensity = 0;
    for (; e < keyed.size() && keyed[e].first == keyed[b].first; ++e) {
      sum += cloud.xyz[keyed[e].second].cast<double>();
      if (cloud.has_intensity()) intensity += cloud.intensity[keyed[e].second];
    }
    const double n = double(e - b);
    out.xyz.push_back((sum / n).cast<float>());
    if (cloud.has_intensity()) out.intensity.push_back(float(intensity / n));
    b = e;
  }
  return out;
}

}  // namespace trafficloc::sim
