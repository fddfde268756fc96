#include <gtest/gtest.h>

#include "trafficloc/core/error.hpp"
#include "trafficloc/sim/capture_protocol.hpp"
#include "trafficloc/sim/tile_association.hpp"

using namespace trafficloc;
using namespace trafficloc::sim;

// Hand-checked case: a camera at the origin looking along +x with a 90 deg field of view on a
// 100 x 100 image sees y/x in [-1, 1) (u = 50 y/x + 49.5 must fall in [-0.5, 99.5)).
TEST(TileAssociation, HandCheckedFractions) {
  PointCloud map;
  std::vector<Tile> tiles(4);
  auto add = [&](int tile, Eigen::Vector3f p) {
    tiles[tile].indices.push_back(std::uint32_t(map.size()));
    map.xyz.push_back(p);
  };
  for (int i = 0; i < 300; ++i) {
    const float s = (i + 0.5f) / 300.f;           // (0, 1)
    add(0, {15.f, -2.f + 4.f * s, 1.f - 2.f * s});  // straight ahead: all inside
    add(1, {-15.f, 4.f * s - 2.f, 0.f});           // behind the camera: none
    add(2, {10.f, -30.f + 60.f * s, 0.f});         // y in (-30, 30): a third inside -> 1/3
    add(3, {10.f, -40.f + 80.f * s, 0.f});         // y in (-40, 40): a quarter inside -> 1/4
  }
  const Intrinsics K = Intrinsics::from_hfov(100, 100, M_PI / 2);
  const Pose look_x = camera_pose({0, 0, 0}, 0, 0);
  const Pose look_back = camera_pose({0, 0, 0}, M_PI, 0);
  const auto links = associate_tiles_with_images(map, tiles, {K, K}, {look_x, look_back});
  ASSERT_EQ(links.size(), 4u);
  ASSERT_EQ(links[0].size(), 1u);
  EXPECT_EQ(links[0][0].image, 0);
  EXPECT_DOUBLE_EQ(links[0][0].fraction, 1.0);
  ASSERT_EQ(links[1].size(), 1u);  // seen only by the camera looking back
  EXPECT_EQ(links[1][0].image, 1);
  ASSERT_EQ(links[2].size(), 1u);
  EXPECT_NEAR(links[2][0].fraction, 100.0 / 300.0, 1e-12);  // 1/3 > 30 %: associated
  EXPECT_TRUE(links[3].empty());                              // 1/4 < 30 %: not associated
  // The threshold is configurable; the strided subset gives nearly the same fraction.
  AssociationOptions loose;
  loose.min_fraction = 0.2;
  loose.max_points_per_tile = 50;
  const auto l2 = associate_tiles_with_images(map, tiles, {K}, {look_x}, loose);
  ASSERT_EQ(l2[3].size(), 1u);
  EXPECT_NEAR(l2[3][0].fraction, 0.25, 0.03);
}

TEST(TileAssociation, MismatchedInputsThrow) {
  PointCloud map;
  map.xyz.push_back({1, 0, 0});
  std::vector<Tile> tiles(1);
  tiles[0].indices = {5};  // beyond the map
  const Intrinsics K = Intrinsics::from_hfov(10, 10, 1.0);
  EXPECT_THROW(associate_tiles_with_images(map, tiles, {K}, {}), Error);
  EXPECT_THROW(associate_tiles_with_images(map, tiles, {K}, {Pose{}}), Error);
}
