// The back-end's floor (pose_floor.hpp) on hand-made localizations: which matches are right
// under the true pose, how many of the final inliers are right, the floor pose itself, and the
// table eval prints from them.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "trafficloc/localize/evaluation.hpp"
#include "trafficloc/localize/pose_floor.hpp"

namespace trafficloc::localize {
namespace {

const Intrinsics kK{256, 256, 255.5, 143.5, 512, 288};

Pose true_pose() {
  Pose T;
  T.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix() *
        Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.t = {0.5, -1.0, 2.0};
  return T;
}

// `right` matches at their true projection plus `noise_px` (alternating signs) and `wrong` ones
// 40 px off; the first `right_inliers` right and `wrong_inliers` wrong ones are marked inliers.
Localization made_up(int right, int wrong, int right_inliers, int wrong_inliers, double noise_px) {
  Localization loc;
  const Pose T = true_pose();
  for (int i = 0; i < right + wrong; ++i) {
    const Eigen::Vector3d x_cam(-6.0 + 0.37 * (i % 31), -3.0 + 0.29 * ((i * 7) % 19), 12.0 + 0.8 * (i % 11));
    const Eigen::Vector3d X = T.inverse() * x_cam;
    Eigen::Vector2d px(kK.fx * x_cam.x() / x_cam.z() + kK.cx, kK.fy * x_cam.y() / x_cam.z() + kK.cy);
    const bool is_right = i < right;
    px += is_right ? Eigen::Vector2d(i % 2 ? noise_px : -noise_px, i % 3 ? noise_px : -noise_px)
                   : Eigen::Vector2d(40.0, -25.0);
    loc.matches_all.pixels.push_back(px);
    loc.matches_all.points.push_back(X);
    loc.inlier.push_back(is_right ? i < right_inliers : i - right < wrong_inliers);
  }
  return loc;
}

TEST(PoseFloor, CountsTheRightMatchesAndTheRightInliers) {
  const PoseFloor f = pose_floor(made_up(30, 12, 20, 5, 0.0), true_pose(), kK, 5.12);
  EXPECT_EQ(f.right_matches, 30);
  EXPECT_EQ(f.right_inliers, 20);
  EXPECT_EQ(f.inliers, 25);
  ASSERT_TRUE(f.floor);  // exact matches: the floor is the true pose
  EXPECT_LT(f.floor->rre_geodesic_deg, 1e-6);
  EXPECT_LT(f.floor->rte_m, 1e-6);
}

TEST(PoseFloor, NoisyRightMatchesGiveAFloorNearTheTruth) {
  // 2 px of noise on 30 matches and the wrong ones 47 px off (outside the 5.12 px threshold):
  // the floor pose is close to the truth but not on it.
  const PoseFloor f = pose_floor(made_up(30, 12, 30, 0, 2.0), true_pose(), kK, 5.12);
  EXPECT_EQ(f.right_matches, 30);
  ASSERT_TRUE(f.floor);
  EXPECT_GT(f.floor->rre_geodesic_deg + f.floor->rte_m, 1e-6);
  EXPECT_LT(f.floor->rre_geodesic_deg, 1.0);
  EXPECT_LT(f.floor->rte_m, 0.5);
}

TEST(PoseFloor, FewerThanSixRightMatchesHaveNoFloor) {
  const PoseFloor f = pose_floor(made_up(5, 20, 5, 20, 0.0), true_pose(), kK, 5.12);
  EXPECT_EQ(f.right_matches, 5);
  EXPECT_EQ(f.right_inliers, 5);
  EXPECT_EQ(f.inliers, 25);
  EXPECT_FALSE(f.floor);
}

TEST(PoseFloor, TableOfASplit) {
  // Three images: right matches 10, 40, 3 (median 10); inliers right 8 + 20 + 0 of 10 + 30 + 10
  // (28 of 50: 56 %); floors: registered, not registered (RRE 12 deg), none.
  EvalResult r;
  r.summary.split = "val";
  ImageResult a, b, c;
  a.floor = {10, 8, 10, PoseErrors{1.0, 0.8, 0.3, 0.3}};
  b.floor = {40, 20, 30, PoseErrors{12.0, 9.0, 0.5, 0.5}};
  c.floor = {3, 0, 10, std::nullopt};
  r.images = {a, b, c};
  const std::string md = pose_floor_markdown({summarise_floor(r)});
  EXPECT_NE(md.find("| val | 3 | 10 | 56.0 | 33.3 | 6.50 | 0.40 |"), std::string::npos) << md;
}

}  // namespace
}  // namespace trafficloc::localize
