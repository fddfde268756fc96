#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/augmentation.hpp"
#include "trafficloc/geometry/correspondences.hpp"
#include "trafficloc/geometry/gal_masks.hpp"

namespace trafficloc {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(GalMasks, TwoPatchesTwoPoints) {
  // 32 x 16 image, stride 16: patch centres at u = 7.5 and 23.5, rays (-0.5, 0, 1), (0.5, 0, 1).
  const Intrinsics K{16, 16, 15.5, 7.5, 32, 16};
  const PatchGrid grid = PatchGrid::for_image(32, 16, 16);
  ASSERT_EQ(grid.count(), 2);
  // The camera sits at (0, 0, -10) looking along +z (pure translation).
  Pose T;
  T.t = {0, 0, 10};
  // A lies on patch 0's ray; B on the optical axis, 26.57 deg from both rays and
  // 10 sin(26.57 deg) = 4.47 m from them.
  const std::vector<Eigen::Vector3f> centres = {{-5, 0, 0}, {0, 0, 0}};
  const std::vector<std::int8_t> seen{1, 1};
  GalThresholds every_patch;  // the geometry alone: no patch loses its negatives
  every_patch.min_i2p_positives = 0;
  const GalMasks m = gal_masks(grid, K, T, centres, seen, every_patch);
  EXPECT_EQ(m.i2p_at(0, 0), kGalPositive);
  EXPECT_EQ(m.i2p_at(1, 0), kGalNegative);  // 53.13 deg
  EXPECT_EQ(m.i2p_at(0, 1), kGalNegative);  // 26.57 deg > 20
  EXPECT_EQ(m.i2p_at(1, 1), kGalNegative);
  EXPECT_EQ(m.p2i_at(0, 0), kGalPositive);  // 0 m
  EXPECT_EQ(m.p2i_at(0, 1), kGalNegative);  // 11.18 sin(53.13 deg) = 8.94 m
  EXPECT_EQ(m.p2i_at(1, 0), kGalIgnored);   // 4.47 m, between 3 and 5
  EXPECT_EQ(m.p2i_at(1, 1), kGalIgnored);

  GalThresholds wide = every_patch;
  wide.theta_up = 30 * kDeg;
  wide.d_up = 4.4;
  const GalMasks w = gal_masks(grid, K, T, centres, seen, wide);
  EXPECT_EQ(w.i2p_at(0, 1), kGalIgnored);   // 26.57 deg now between 10 and 30
  EXPECT_EQ(w.p2i_at(1, 0), kGalNegative);  // 4.47 m > 4.4

  // Behind the camera: the nearest point of the ray is the camera centre.
  const GalMasks behind = gal_masks(grid, K, T, {{-1, 0, -12}}, {1}, every_patch);
  EXPECT_EQ(behind.i2p_at(0, 0), kGalNegative);
  EXPECT_EQ(behind.p2i_at(0, 0), kGalPositive);  // |(-1, 0, -2)| = 2.24 m < 3
  GalThresholds bad;
  bad.d_low = 6;
  EXPECT_THROW(gal_masks(grid, K, T, centres, seen, bad), Error);
  EXPECT_THROW(gal_masks(grid, K, T, centres, {1}), Error);  // one flag for two centres
}

// A group the camera cannot see (hidden behind a facade, say) has no patch to attend to: it is
// never a positive, its P2I row is ignored, and it stays an I2P negative where the angle says so.
// A patch with too few positives keeps no negatives.
TEST(GalMasks, HiddenGroupsCarryNoPositives) {
  const Intrinsics K{16, 16, 15.5, 7.5, 32, 16};
  const PatchGrid grid = PatchGrid::for_image(32, 16, 16);
  Pose T;
  T.t = {0, 0, 10};
  // A on patch 0's ray (seen); H on the same ray farther away (hidden behind A's surface).
  const std::vector<Eigen::Vector3f> centres = {{-5, 0, 0}, {-10, 0, 10}};
  GalThresholds t;
  t.min_i2p_positives = 1;
  const GalMasks m = gal_masks(grid, K, T, centres, {1, 0}, t);
  EXPECT_EQ(m.i2p_at(0, 0), kGalPositive);
  EXPECT_EQ(m.i2p_at(0, 1), kGalIgnored);  // on the ray but hidden: not a positive
  EXPECT_EQ(m.p2i_at(1, 0), kGalIgnored);  // 0 m from the ray, hidden
  EXPECT_EQ(m.p2i_at(1, 1), kGalIgnored);  // far from patch 1's ray, hidden: still ignored
  EXPECT_EQ(m.p2i_at(0, 0), kGalPositive);
  // Patch 1 has no positive: its negatives (A and H, 53 deg away) are dropped ...
  EXPECT_EQ(m.i2p_at(1, 0), kGalIgnored);
  EXPECT_EQ(m.i2p_at(1, 1), kGalIgnored);
  // ... unless the rule is off; a hidden group is then an ordinary negative.
  t.min_i2p_positives = 0;
  const GalMasks all = gal_masks(grid, K, T, centres, {1, 0}, t);
  EXPECT_EQ(all.i2p_at(1, 0), kGalNegative);
  EXPECT_EQ(all.i2p_at(1, 1), kGalNegative);
  // Everything seen: H becomes patch 0's positive too.
  EXPECT_EQ(gal_masks(grid, K, T, centres, {1, 1}, t).i2p_at(0, 1), kGalPositive);
}

TEST(Correspondences, PatchAndFinePixelOfVisibleCentres) {
  const Intrinsics K{100, 100, 63.5, 31.5, 128, 64};
  const Pose I;
  auto at = [&](double u, double v, double z) {
    return Eigen::Vector3f(float((u - K.cx) * z / K.fx), float((v - K.cy) * z / K.fy), float(z));
  };
  const std::vector<Eigen::Vector3f> centres = {at(0, 0, 5), at(-3, 0, 5), at(40.2, 17.9, 8),
                                                at(127.4, 63.4, 20), at(10, 10, -5),
                                                at(50, 20, 30)};
  DepthMap dm{128, 64, std::vector<float>(128 * 64, 100.f)};
  dm.depth[20 * 128 + 50] = 10.f;  // an occluder in front of the last centre
  const auto gt = group_correspondences(centres, K, I, {}, &dm);
  ASSERT_EQ(gt.size(), 3u);
  EXPECT_EQ(gt[0].group, 0u);
  EXPECT_EQ(gt[0].patch, Eigen::Vector2i(0, 0));
  EXPECT_NEAR(gt[0].fine_pixel.x(), -0.25, 1e-6);
  EXPECT_EQ(gt[1].group, 2u);
  EXPECT_EQ(gt[1].patch, Eigen::Vector2i(2, 1));  // 40.2 / 16 -> 2, 17.9 / 16 -> 1
  EXPECT_EQ(gt[1].patch_index, 1 * 8 + 2);
  EXPECT_NEAR(gt[1].pixel.x(), 40.2, 1e-4);
  EXPECT_NEAR(gt[1].fine_pixel.y(), (17.9 + 0.5) / 2 - 0.5, 1e-4);
  EXPECT_NEAR(gt[1].depth, 8.0, 1e-5);
  EXPECT_EQ(gt[2].group, 3u);
  EXPECT_EQ(gt[2].patch, Eigen::Vector2i(7, 3));
  // Without the depth map the occluded centre counts.
  EXPECT_EQ(group_correspondences(centres, K, I).size(), 4u);
}

TEST(Augmentation, PointShiftKeepsProjectionsAndCropChangesFocal) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-5.f, 5.f);
  std::vector<Eigen::Vector3f> pts(50);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  Pose T_cam_world;
  T_cam_world.R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T_cam_world.t = {1, 2, 30};
  const Pose aug = random_point_augmentation({}, 17);
  EXPECT_NEAR(aug.R(2, 2), 1.0, 1e-12);  // rotation about z only
  EXPECT_EQ(aug.t.z(), 0.0);
  EXPECT_LE(aug.t.head<2>().cwiseAbs().maxCoeff(), 0.1);
  auto moved = pts;
  transform_points(moved, aug);
  const Pose T_cam_aug = pose_in_augmented_frame(T_cam_world, aug);
  for (std::size_t i = 0; i < pts.size(); ++i)
    EXPECT_LT((T_cam_world * pts[i].cast<double>() - T_cam_aug * moved[i].cast<double>()).norm(),
              1e-5);

  const Intrinsics K = Intrinsics::from_hfov(512, 288, 90 * kDeg);
  const CentreCrop crop = random_centre_crop(K, {.min_scale = 0.5, .max_scale = 0.5}, 3);
  EXPECT_EQ(crop.width, 256);
  EXPECT_EQ(crop.height, 144);
  EXPECT_EQ(crop.x0, 128);
  EXPECT_EQ(crop.y0, 72);
  EXPECT_NEAR(crop.K_resized.fx, 2 * K.fx, 1e-9);
  EXPECT_NEAR(crop.K_resized.cx, K.cx, 1e-9);
  EXPECT_NEAR(crop.K_resized.cy, K.cy, 1e-9);
  // A world point's pixel in the resized crop equals the crop-and-resize of its pixel.
  const Eigen::Vector3d x(0.3, -0.2, 1.0);
  const double u0 = K.fx * x.x() / x.z() + K.cx;
  const double u1 = crop.K_resized.fx * x.x() / x.z() + crop.K_resized.cx;
  EXPECT_NEAR(u1, (u0 - crop.x0 + 0.5) * 2.0 - 0.5, 1e-9);
  const CentreCrop r = random_centre_crop(K, {}, 5);
  EXPECT_GE(r.width, int(0.6 * 512) - 1);
  EXPECT_LE(r.width, 512);
  EXPECT_THROW(random_centre_crop(K, {.min_scale = 0.0, .max_scale = 1.0}, 1), Error);
}

}  // namespace
}  // namespace trafficloc
