#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/tiling.hpp"

namespace trafficloc {
namespace {

PointCloud box_cloud(std::size_t n, Eigen::Vector3f lo, Eigen::Vector3f hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i)
    c.xyz.push_back(lo + (hi - lo).cwiseProduct(Eigen::Vector3f(u(rng), u(rng), u(rng))));
  // The exact corners, so the extent is known.
  c.xyz.push_back(lo);
  c.xyz.push_back(hi);
  return c;
}

TEST(Tiling, CarlaMapGivesThreeByThreeTilesCoveringEveryPoint) {
  const PointCloud map = box_cloud(20000, {-50, -50, -5}, {50, 50, 45}, 1);
  const auto tiles = make_tiles(map, {.size = 50.f, .stride = 25.f, .min_points = 0});
  ASSERT_EQ(tiles.size(), 9u);
  std::vector<int> covered(map.size(), 0);
  for (const Tile& t : tiles) {
    EXPECT_FLOAT_EQ(t.size, 50.f);
    EXPECT_FLOAT_EQ(t.min_corner.z(), -5.f);
    // A tile's points are exactly the map points inside its closed cube (brute force).
    std::vector<std::uint32_t> expected;
    for (std::uint32_t i = 0; i < map.size(); ++i)
      if (t.contains(map.xyz[i])) expected.push_back(i);
    EXPECT_EQ(t.indices, expected);
    for (auto i : t.indices) ++covered[i];
  }
  EXPECT_EQ(std::count(covered.begin(), covered.end(), 0), 0);
  // Corner points: the min corner is in one tile only; a point at the centre in all nine.
  EXPECT_EQ(covered[map.size() - 2], 1);
  EXPECT_EQ(tiles.front().min_corner, Eigen::Vector3f(-50, -50, -5));
  EXPECT_EQ(tiles.back().min_corner, Eigen::Vector3f(0, 0, -5));
}

TEST(Tiling, UnevenExtentIsStillCoveredAndSparseTilesAreDropped) {
  PointCloud map = box_cloud(5000, {0, 0, 0}, {61, 30, 10}, 2);
  // A far, sparse cluster that makes its own tiles.
  for (int i = 0; i < 10; ++i) map.xyz.emplace_back(300.f + i, 0.f, 0.f);
  const auto all = make_tiles(map, {.size = 20.f, .stride = 15.f, .min_points = 0});
  std::vector<int> covered(map.size(), 0);
  for (const Tile& t : all)
    for (auto i : t.indices) ++covered[i];
  EXPECT_EQ(std::count(covered.begin(), covered.end(), 0), 0);

  const auto kept = make_tiles(map, {.size = 20.f, .stride = 15.f, .min_points = 11});
  for (const Tile& t : kept) EXPECT_GE(t.indices.size(), 11u);
  for (const Tile& t : kept) EXPECT_LT(t.min_corner.x(), 290.f);
  EXPECT_LT(kept.size(), all.size());
}

TEST(Tiling, RejectsBadOptions) {
  const PointCloud map = box_cloud(10, {0, 0, 0}, {1, 1, 1}, 3);
  EXPECT_THROW(make_tiles(PointCloud{}), Error);
  EXPECT_THROW(make_tiles(map, {.size = 0.f}), Error);
  EXPECT_THROW(make_tiles(map, {.size = 10.f, .stride = 20.f}), Error);
  PointCloud nan_map = map;
  nan_map.xyz[3].x() = std::nanf("");
  EXPECT_THROW(make_tiles(nan_map), Error);
}

TEST(TileSampling, ExactCountSeededWithAndWithoutReplacement) {
  Tile t;
  t.size = 1.f;
  for (std::uint32_t i = 0; i < 1000; ++i) t.indices.push_back(3 * i);

  const auto a = sample_tile_points(t, 600, 42);
  EXPECT_EQ(a.size(), 600u);
  EXPECT_EQ(a, sample_tile_points(t, 600, 42));
  EXPECT_NE(a, sample_tile_points(t, 600, 43));
  EXPECT_EQ(std::set<std::uint32_t>(a.begin(), a.end()).size(), 600u);  // no repeats
  for (auto i : a) EXPECT_EQ(i % 3, 0u);

  const auto b = sample_tile_points(t, 2500, 7);
  EXPECT_EQ(b.size(), 2500u);
  // Every point of the tile appears at least once.
  EXPECT_EQ(std::set<std::uint32_t>(b.begin(), b.end()).size(), 1000u);
  EXPECT_THROW(sample_tile_points(Tile{}, 10, 1), Error);
}

TEST(TileNormalisation, MapsTileOntoUnitCubeAndBack) {
  Tile t;
  t.min_corner = {-50, 25, -5};
  t.size = 50.f;
  for (auto range : {NormalisedRange::zero_to_one, NormalisedRange::minus_one_to_one}) {
    const auto n = tile_normalisation(t, range);
    const float lo = range == NormalisedRange::zero_to_one ? 0.f : -1.f;
    EXPECT_TRUE(n.to_normalised(t.min_corner).isApprox(Eigen::Vector3f::Constant(lo)));
    EXPECT_TRUE(n.to_normalised(t.min_corner + Eigen::Vector3f::Constant(50.f))
                    .isApprox(Eigen::Vector3f::Constant(1.f)));
    const Eigen::Vector3f p(-12.5f, 40.f, 7.f);
    EXPECT_TRUE(n.to_world(n.to_normalised(p)).isApprox(p, 1e-6f));
  }
}

}  // namespace
}  // namespace trafficloc
