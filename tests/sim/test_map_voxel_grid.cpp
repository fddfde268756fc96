#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/voxel_downsample.hpp"
#include "trafficloc/sim/map_voxel_grid.hpp"
#include "trafficloc/sim/random.hpp"

using namespace trafficloc;

namespace {
using Key = std::tuple<long, long, long>;
Key key_of(const Eigen::Vector3f& p, float leaf) {
  return {long(std::floor(p.x() / leaf)), long(std::floor(p.y() / leaf)), long(std::floor(p.z() / leaf))};
}
}  // namespace

TEST(MapVoxelGrid, MatchesPclVoxelGridAndBruteForceCentroids) {
  sim::Rng rng(5);
  PointCloud cloud;
  for (int i = 0; i < 60000; ++i) {
    // Clustered points, with negative coordinates and points exactly on voxel borders.
    const float x = float(rng.uniform(-6, 6)), y = float(rng.uniform(-3, 9));
    const float z = i % 7 == 0 ? 0.4f : float(rng.uniform(-1, 2));
    cloud.xyz.emplace_back(x, y, z);
    cloud.intensity.push_back(float(rng.uniform()));
  }
  const float leaf = 0.2f;
  const PointCloud ours = sim::voxel_grid_centroids(cloud, leaf);
  const PointCloud pcl = voxel_downsample(cloud, leaf);
  ASSERT_EQ(ours.size(), pcl.size());
  // Brute force: the centroid of each voxel's points.
  std::map<Key, std::tuple<Eigen::Vector3d, double, int>> voxels;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    auto& [sum, in, n] = voxels[key_of(cloud.xyz[i], leaf)];
    if (n == 0) sum.setZero(), in = 0;
    sum += cloud.xyz[i].cast<double>(), in += cloud.intensity[i], ++n;
  }
  ASSERT_EQ(ours.size(), voxels.size());
  std::map<Key, std::size_t> pcl_index;
  for (std::size_t i = 0; i < pcl.size(); ++i) pcl_index[key_of(pcl.xyz[i], leaf)] = i;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const Key k = key_of(ours.xyz[i], leaf);
    ASSERT_TRUE(voxels.count(k));
    const auto& [sum, in, n] = voxels[k];
    EXPECT_NEAR((ours.xyz[i].cast<double>() - sum / n).norm(), 0, 1e-5);
    EXPECT_NEAR(ours.intensity[i], in / n, 1e-5);
    ASSERT_TRUE(pcl_index.count(k));
    EXPECT_NEAR((ours.xyz[i] - pcl.xyz[pcl_index[k]]).norm(), 0, 1e-4);
  }
  EXPECT_THROW(sim::voxel_grid_centroids(cloud, 0.f), Error);
  PointCloud far;
  far.xyz.emplace_back(1e6f, 0.f, 0.f);
  EXPECT_THROW(sim::voxel_grid_centroids(far, 0.2f), Error);
}
