#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/voxel_downsample.hpp"

namespace trafficloc {
namespace {

// Brute-force reference: centroid (and mean intensity) of the points of each voxel.
std::map<std::array<long, 3>, Eigen::Vector4d> reference(const PointCloud& c, float leaf) {
  std::map<std::array<long, 3>, std::pair<Eigen::Vector4d, int>> acc;
  const float inv = 1.f / leaf;
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::array<long, 3> key;
    for (int a = 0; a < 3; ++a) key[a] = static_cast<long>(std::floor(c.xyz[i][a] * inv));
    auto& [sum, n] = acc[key];
    if (n == 0) sum.setZero();
    sum.head<3>() += c.xyz[i].cast<double>();
    sum[3] += c.has_intensity() ? c.intensity[i] : 0.0;
    ++n;
  }
  std::map<std::array<long, 3>, Eigen::Vector4d> out;
  for (auto& [key, v] : acc) out[key] = v.first / v.second;
  return out;
}

void expect_matches_reference(const PointCloud& in, float leaf, double tol) {
  const PointCloud out = voxel_downsample(in, leaf);
  const auto ref = reference(in, leaf);
  ASSERT_EQ(out.size(), ref.size());
  ASSERT_EQ(out.has_intensity(), in.has_intensity());
  std::map<std::array<long, 3>, int> seen;
  for (std::size_t i = 0; i < out.size(); ++i) {
    // The centroid lies in its voxel, so it names the voxel (away from voxel faces).
    std::array<long, 3> key;
    for (int a = 0; a < 3; ++a) key[a] = static_cast<long>(std::floor(out.xyz[i][a] / leaf));
    auto it = ref.find(key);
    ASSERT_NE(it, ref.end()) << "output point " << i << " is in no input voxel";
    EXPECT_LE((out.xyz[i].cast<double>() - it->second.head<3>()).cwiseAbs().maxCoeff(), tol);
    if (in.has_intensity()) {
      EXPECT_NEAR(out.intensity[i], it->second[3], 1e-3);
    }
    EXPECT_EQ(++seen[key], 1) << "voxel reported twice";
  }
}

// Points at voxel centres plus a small jitter, so no centroid lies on a voxel face.
PointCloud jittered_grid_cloud(std::size_t n, float extent, float leaf, unsigned seed,
                               bool intensity) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> cell(0, static_cast<int>(extent / leaf) - 1);
  std::uniform_int_distribution<int> zcell(0, 20);
  std::uniform_real_distribution<float> jitter(-0.3f * leaf, 0.3f * leaf);
  std::uniform_int_distribution<int> repeat(1, 3);
  PointCloud c;
  while (c.size() < n) {
    const Eigen::Vector3f centre((cell(rng) + 0.5f) * leaf - 0.5f * extent,
                                 (cell(rng) + 0.5f) * leaf, (zcell(rng) + 0.5f) * leaf);
    for (int r = repeat(rng); r > 0; --r) {
      c.xyz.push_back(centre + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng)));
      if (intensity) c.intensity.push_back(float(c.size() % 17));
    }
  }
  return c;
}

TEST(VoxelDownsample, MatchesBruteForce) {
  expect_matches_reference(jittered_grid_cloud(5000, 20.f, 0.5f, 3, true), 0.5f, 1e-4);
}

TEST(VoxelDownsample, LargeExtentSmallLeafIsSplitIntoChunks) {
  // 4 km x 4 km at 1 cm: ~1.6e11 voxels in the bounding box, far beyond 32-bit indices.
  const PointCloud in = jittered_grid_cloud(20000, 4000.f, 0.01f, 5, false);
  expect_matches_reference(in, 0.01f, 1e-3);
  EXPECT_LT(voxel_downsample(in, 0.01f).size(), in.size());
}

TEST(VoxelDownsample, RejectsBadLeaf) {
  PointCloud c;
  c.xyz.emplace_back(0, 0, 0);
  EXPECT_THROW(voxel_downsample(c, 0.f), Error);
  EXPECT_THROW(voxel_downsample(c, -1.f), Error);
  EXPECT_THROW(voxel_downsample(c, std::nanf("")), Error);
  EXPECT_TRUE(voxel_downsample(PointCloud{}, 0.1f).empty());
}

}  // namespace
}  // namespace trafficloc
