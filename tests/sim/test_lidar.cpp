#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/sim/lidar.hpp"

using namespace trafficloc;
using namespace trafficloc::sim;

namespace {

TriangleMesh ground_and_wall(bool wall) {
  TriangleMesh m;
  const Surface asphalt{Material::asphalt, Eigen::Vector3f::Constant(0.1f), 0};
  m.add_quad({-500, -500, 0}, {500, -500, 0}, {500, 500, 0}, {-500, 500, 0}, asphalt);
  if (wall) {
    const Surface paint{Material::sign_face, Eigen::Vector3f::Constant(0.5f), 1};
    m.add_quad({30, -300, -1}, {30, 300, -1}, {30, 300, 80}, {30, -300, 80}, paint);
  }
  return m;
}

LidarSettings small_lidar() {
  LidarSettings s;
  s.channels = 8;
  s.points_per_second = 8 * 360 * 10;  // 360 azimuth steps per rotation
  s.speed = 10;
  s.range_noise = 0;
  return s;
}

const Eigen::AlignedBox3f kEverywhere(Eigen::Vector3f::Constant(-1e4f), Eigen::Vector3f::Constant(1e4f));

}  // namespace

TEST(Lidar, GroundReturnsLieOnTheGroundAtTheChannelRanges) {
  const TriangleMesh m = ground_and_wall(false);
  RayCaster world({&m});
  const LidarSettings s = small_lidar();
  LidarScanStats stats;
  const PointCloud pc = simulate_lidar_drive(world, {{0, 0}, {10, 0}}, s, kEverywhere, 1, 2, &stats);
  EXPECT_EQ(stats.scans, 10u);  // 1 s at 10 Hz
  EXPECT_EQ(stats.rays, 10u * 360 * 8);
  // 8 channels from -30 to +10 deg: six point down and reach the ground within 100 m.
  EXPECT_EQ(pc.size(), 10u * 360 * 6);
  ASSERT_EQ(pc.intensity.size(), pc.size());
  for (std::size_t i = 0; i < pc.size(); ++i) {
    EXPECT_NEAR(pc.xyz[i].z(), 0.f, 1e-3f);
    EXPECT_GT(pc.intensity[i], 0.f);
    EXPECT_LE(pc.intensity[i], lidar_reflectivity(Material::asphalt));
  }
  // The steepest channel (-30 deg) hits the ground at mount_height / tan(30 deg) from the
  // sensor. In the first rotation every ray returns, so point i comes from azimuth step i / 6
  // and channel i % 6, when the sensor was at x = step / 360 (10 m/s, 10 Hz).
  for (std::size_t i = 0; i < 360 * 6; i += 6) {
    const Eigen::Vector2d sensor(double(i / 6) / 360.0, 0.0);
    EXPECT_NEAR((pc.xyz[i].head<2>().cast<double>() - sensor).norm(), s.mount_height / std::tan(30 * M_PI / 180),
                1e-3);
  }
}

TEST(Lidar, WallReturnsLieOnTheWallAndNoiseHasTheConfiguredSpread) {
  const TriangleMesh m = ground_and_wall(true);
  RayCaster world({&m});
  LidarSettings s = small_lidar();
  const PointCloud exact = simulate_lidar_drive(world, {{0, 0}, {1, 0}}, s, kEverywhere, 1, 2);
  std::size_t wall = 0;
  for (const auto& p : exact.xyz)
    if (p.z() > 0.05f) {
      EXPECT_NEAR(p.x(), 30.f, 1e-3f);
      ++wall;
    }
  EXPECT_GT(wall, 100u);
  s.range_noise = 0.03;
  const PointCloud noisy = simulate_lidar_drive(world, {{0, 0}, {1, 0}}, s, kEverywhere, 1, 2);
  ASSERT_EQ(noisy.size(), exact.size());
  double sum2 = 0;
  for (std::size_t i = 0; i < exact.size(); ++i) sum2 += (noisy.xyz[i] - exact.xyz[i]).squaredNorm();
  EXPECT_NEAR(std::sqrt(sum2 / exact.size()), 0.03, 0.003);
}

TEST(Lidar, SameSeedSamePointsWhateverTheThreads) {
  const TriangleMesh m = ground_and_wall(true);
  RayCaster world({&m});
  LidarSettings s = small_lidar();
  s.range_noise = 0.02;
  const auto a = simulate_lidar_drive(world, {{0, 0}, {5, 3}, {9, 9}}, s, kEverywhere, 42, 1);
  const auto b = simulate_lidar_drive(world, {{0, 0}, {5, 3}, {9, 9}}, s, kEverywhere, 42, 2);
  const auto c = simulate_lidar_drive(world, {{0, 0}, {5, 3}, {9, 9}}, s, kEverywhere, 43, 2);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a.xyz == b.xyz);
  EXPECT_TRUE(a.intensity == b.intensity);
  EXPECT_FALSE(a.xyz == c.xyz);
}

TEST(Lidar, CropAndBadSettings) {
  const TriangleMesh m = ground_and_wall(false);
  RayCaster world({&m});
  const Eigen::AlignedBox3f crop(Eigen::Vector3f(-5, -5, -1), Eigen::Vector3f(5, 5, 1));
  const auto pc = simulate_lidar_drive(world, {{0, 0}, {1, 0}}, small_lidar(), crop, 1, 2);
  EXPECT_GT(pc.size(), 0u);
  for (const auto& p : pc.xyz) EXPECT_TRUE(crop.contains(p));
  LidarSettings bad = small_lidar();
  bad.channels = 0;
  EXPECT_THROW(simulate_lidar_drive(world, {{0, 0}, {1, 0}}, bad, crop, 1), Error);
  EXPECT_THROW(simulate_lidar_drive(world, {{0, 0}}, small_lidar(), crop, 1), Error);
}

TEST(Lidar, DriveVisitsEveryRoadInBothDirections) {
  const auto scene = build_intersection_scene(world_style("city"), 2);
  const auto path = drive_through_every_road(scene, 60);
  for (const auto& arm : scene.arms) {
    int in = 0, out = 0;
    for (const auto& p : path) {
      const float s = p.dot(arm.direction), l = p.dot(arm.normal);
      if (s > 55) (l > 0 ? in : out)++;
    }
    EXPECT_GE(in, 1);
    EXPECT_GE(out, 1);
  }
}
