// Voxel downsampling with PCL's VoxelGrid. VoxelGrid numbers its voxels with 32-bit integers and
// returns the input unchanged (with a warning) when the bounding box holds more voxels than
// that; we therefore split the cloud into voxel-aligned chunks that each fit. PCL aligns voxels
// to the origin (index = floor(x / leaf)), so splitting on voxel boundaries changes nothing.
#include "trafficloc/geometry/voxel_downsample.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "trafficloc/core/error.hpp"

namespace trafficloc {
namespace {

// Keep well below INT32_MAX: PCL's own count and its index arithmetic differ by a voxel per axis.
constexpr std::int64_t kMaxVoxelsPerChunk = std::numeric_limits<std::int32_t>::max() / 4;

struct VoxelRange {
  std::array<std::int64_t, 3> lo, hi;
  std::int64_t count() const {
    return (hi[0] - lo[0] + 2) * (hi[1] - lo[1] + 2) * (hi[2] - lo[2] + 2);
  }
};

void filter_chunk(const pcl::PointCloud<pcl::PointXYZI>::Ptr& chunk, float leaf,
                  pcl::PointCloud<pcl::PointXYZI>& out) {
  pcl::VoxelGrid<pcl::PointXYZI> grid;
  grid.setInputCloud(chunk);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setDownsampleAllData(true);
  pcl::PointCloud<pcl::PointXYZI> filtered;
  grid.filter(filtered);
  out += filtered;
}

// Integer voxel coordinates of a point, computed like PCL does (float inverse leaf, floor).
std::array<std::int64_t, 3> voxel_of(const pcl::PointXYZI& p, float inverse_leaf) {
  return {static_cast<std::int64_t>(std::floor(p.x * inverse_leaf)),
          static_cast<std::int64_t>(std::floor(p.y * inverse_leaf)),
          static_cast<std::int64_t>(std::floor(p.z * inverse_leaf))};
}

void downsample_recursive(const pcl::PointCloud<pcl::PointXYZI>::Ptr& chunk, float leaf,
                          float inverse_leaf, pcl::PointCloud<pcl::PointXYZI>& out) {
  if (chunk->empty()) return;
  VoxelRange range{voxel_of((*chunk)[0], inverse_leaf), voxel_of((*chunk)[0], inverse_leaf)};
  for (const auto& p : *chunk) {
    const auto v = voxel_of(p, inverse_leaf);
    for (int a = 0; a < 3; ++a) {
      range.lo[a] = std::min(range.lo[a], v[a]);
      range.hi[a] = std::max(range.hi[a], v[a]);
    }
  }
  if (range.count() <= kMaxVoxelsPerChunk) {
    filter_chunk(chunk, leaf, out);
    return;
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (range.hi[a] - range.lo[a] > range.hi[axis] - range.lo[axis]) axis = a;
  const std::int64_t split = range.lo[axis] + (range.hi[axis] - range.lo[axis]) / 2;
  pcl::PointCloud<pcl::PointXYZI>::Ptr halves[2] = {
      pcl::make_shared<pcl::PointCloud<pcl::PointXYZI>>(),
      pcl::make_shared<pcl::PointCloud<pcl::PointXYZI>>()};
  for (const auto& p : *chunk) halves[voxel_of(p, inverse_leaf)[axis] <= split ? 0 : 1]->push_back(p);
  chunk->clear();  // release before recursing: only the halves are needed now
  for (auto& half : halves) downsample_recursive(half, leaf, inverse_leaf, out);
}

}  // namespace

PointCloud voxel_downsample(const PointCloud& cloud, float leaf) {
  TL_CHECK(std::isfinite(leaf) && leaf > 0.f,
           "voxel_downsample: the leaf size must be positive, got " << leaf);
  TL_CHECK(!cloud.has_intensity() || cloud.intensity.size() == cloud.size(),
           "voxel_downsample: " << cloud.intensity.size() << " intensities for " << cloud.size()
                                << " points");
  PointCloud result;
  if (cloud.empty()) return result;

  const float inverse_leaf = 1.0f / leaf;
  auto input = pcl::make_shared<pcl::PointCloud<pcl::PointXYZI>>();
  input->reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.xyz[i];
    if (!p.allFinite()) continue;  // VoxelGrid drops them as well
    TL_CHECK((p.cwiseAbs() * inverse_leaf).maxCoeff() < 1e9f,
             "voxel_downsample: point " << i << " is too far from the origin for leaf " << leaf);
    pcl::PointXYZI q;
    q.x = p.x();
    q.y = p.y();
    q.z = p.z();
    q.intensity = cloud.has_intensity() ? cloud.intensity[i] : 0.f;
    input->push_back(q);
  }
  pcl::PointCloud<pcl::PointXYZI> out;
  downsample_recursive(input, leaf, inverse_leaf, out);

  result.xyz.reserve(out.size());
  if (cloud.has_intensity()) result.intensity.reserve(out.size());
  for (const auto& q : out) {
    result.xyz.emplace_back(q.x, q.y, q.z);
    if (cloud.has_intensity()) result.intensity.push_back(q.intensity);
  }
  return result;
}

}  // namespace trafficloc
