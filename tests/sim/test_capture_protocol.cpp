#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/projection.hpp"
#include "trafficloc/sim/capture_protocol.hpp"
#include "trafficloc/sim/intersection_scene.hpp"

using namespace trafficloc;
using namespace trafficloc::sim;

namespace {
// Height, yaw and pitch read back from a pose, independently of camera_pose().
void decompose(const Pose& T, double& height, double& yaw_deg, double& pitch_deg, double& roll_z) {
  const Eigen::Vector3d forward = T.R.row(2).transpose();  // camera z in the world
  const Eigen::Vector3d right = T.R.row(0).transpose();
  height = T.centre().z();
  pitch_deg = std::asin(-forward.z()) * 180 / M_PI;
  yaw_deg = std::atan2(forward.y(), forward.x()) * 180 / M_PI;
  if (yaw_deg < -1e-9) yaw_deg += 360;
  roll_z = right.z();  // 0: the image's horizontal axis is level
}
}  // namespace

TEST(CaptureProtocol, PaperCountsPerSplit) {
  const CaptureProtocol p;
  EXPECT_EQ(p.train.count(), 768u);
  EXPECT_EQ(p.test.count(), 288u);
  EXPECT_EQ(p.test_hard.count(), 288u);
  EXPECT_EQ(capture_views(p.train, Split::train).size(), 768u);
  EXPECT_EQ(capture_views(p.test, Split::test).size(), 288u);
  EXPECT_EQ(capture_views(p.test_hard, Split::test_hard).size(), 288u);
}

TEST(CaptureProtocol, EveryPoseHasItsConfiguredHeightPitchAndYaw) {
  const CaptureProtocol p;
  for (Split s : {Split::train, Split::test, Split::test_hard}) {
    const auto views = capture_views(p.of(s), s);
    std::set<double> heights, pitches, yaws;
    for (const auto& v : views) {
      double h, yaw, pitch, roll;
      decompose(v.T_cam_world, h, yaw, pitch, roll);
      EXPECT_NEAR(h, v.height, 1e-9);
      EXPECT_NEAR(pitch, v.pitch_deg, 1e-9);
      EXPECT_NEAR(std::remainder(yaw - v.yaw_deg, 360.0), 0.0, 1e-9);
      EXPECT_NEAR(roll, 0.0, 1e-12);
      EXPECT_NEAR((v.T_cam_world.R * v.T_cam_world.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
      EXPECT_NEAR(v.T_cam_world.R.determinant(), 1.0, 1e-12);
      heights.insert(v.height), pitches.insert(v.pitch_deg), yaws.insert(v.yaw_deg);
    }
    const auto& sp = p.of(s);
    EXPECT_EQ(heights, std::set<double>(sp.heights.begin(), sp.heights.end()));
    EXPECT_EQ(pitches, std::set<double>(sp.pitches_deg.begin(), sp.pitches_deg.end()));
    EXPECT_EQ(yaws.size(), 8u);
  }
  // The hard split's pitches are unseen in training.
  for (double a : p.test_hard.pitches_deg)
    for (double b : p.train.pitches_deg) EXPECT_NE(a, b);
}

TEST(CaptureProtocol, TestPositionsDifferFromTrainPositions) {
  const CaptureProtocol p;
  const auto train = capture_views(p.train, Split::train);
  const auto test = capture_views(p.test, Split::test);
  for (const auto& a : test)
    for (const auto& b : train) EXPECT_GT((a.position - b.position).norm(), 0.5);
}

TEST(CaptureProtocol, PoseLooksWhereItShould) {
  // Yaw 90 deg (looking along +y), pitch 30 deg down from (1, 2, 7): a point ahead on that ray
  // projects to the principal point; a point to the camera's right (world +x) lands right of it.
  const Pose T = camera_pose({1, 2, 7}, M_PI / 2, M_PI / 6);
  const Intrinsics K = Intrinsics::from_hfov(512, 288, M_PI / 2);
  const Eigen::Vector3d ahead = Eigen::Vector3d(1, 2, 7) + 10 * Eigen::Vector3d(0, std::cos(M_PI / 6), -std::sin(M_PI / 6));
  const auto p = project_point(ahead, K, T);
  EXPECT_NEAR(p.pixel.x(), K.cx, 1e-9);
  EXPECT_NEAR(p.pixel.y(), K.cy, 1e-9);
  EXPECT_NEAR(p.depth, 10, 1e-9);
  const auto r = project_point(ahead + Eigen::Vector3d(1, 0, 0), K, T);
  EXPECT_GT(r.pixel.x(), K.cx + 10);
  const auto up = project_point(ahead + Eigen::Vector3d(0, 0, 1), K, T);
  EXPECT_LT(up.pixel.y(), K.cy - 10);
}

TEST(CaptureProtocol, CamerasStayOutOfBuildings) {
  for (const auto& style : world_styles()) {
    const IntersectionScene scene = build_intersection_scene(style, 3);
    const auto views = capture_views(CaptureProtocol{}.train, Split::train, &scene);
    for (const auto& v : views) {
      for (const auto& b : scene.static_boxes) {
        if (b.base_z + b.size.z() < v.height) continue;
        EXPECT_FALSE(b.contains(v.position.cast<float>(), 0.5f)) << style.name << " camera " << v.index;
      }
      for (const auto& b : scene.overhead_boxes)
        EXPECT_FALSE(b.contains(v.position.cast<float>(), 0.5f)) << style.name << " camera " << v.index;
    }
    if (style.traffic_lights) EXPECT_FALSE(scene.overhead_boxes.empty()) << style.name;
  }
}

TEST(CaptureProtocol, EmptyProtocolAndUnknownSplitAreErrors) {
  SplitProtocol p;
  EXPECT_THROW(capture_views(p, Split::train), Error);  // no heights
  EXPECT_THROW(split_from_name("validation"), Error);
  EXPECT_EQ(split_from_name("test_hard"), Split::test_hard);
}
