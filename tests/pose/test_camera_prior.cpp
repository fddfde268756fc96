// The roadside camera prior: attitude angles on analytic poses, the ground under a map, the
// prior's checks, and RANSAC choosing the camera the prior allows where the plain loop picks an
// upside-down or underground pose with more support.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/pose/camera_prior.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"
#include "trafficloc/pose/pose_hypotheses.hpp"

namespace trafficloc {
namespace {

constexpr double kRad = std::numbers::pi / 180;

// A camera at `centre` with heading `yaw` (about z from +x), looking `pitch` down, rolled `roll`
// about its optical axis (positive turns its x axis down), degrees.
Pose camera_at(const Eigen::Vector3d& centre, double yaw, double pitch, double roll = 0) {
  const double y = yaw * kRad, p = pitch * kRad, r = roll * kRad;
  const Eigen::Vector3d f(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), -std::sin(p));
  const Eigen::Vector3d right0(std::sin(y), -std::cos(y), 0), down0 = f.cross(right0);
  const Eigen::Vector3d right = std::cos(r) * right0 + std::sin(r) * down0,
                        down = std::cos(r) * down0 - std::sin(r) * right0;
  Pose T;
  T.R.row(0) = right;
  T.R.row(1) = down;
  T.R.row(2) = f;
  T.t = -T.R * centre;
  return T;
}

PointCloud flat_ground(double z, double half = 40, double step = 0.5) {
  PointCloud c;
  for (double x = -half; x <= half; x += step)
    for (double y = -half; y <= half; y += step) c.xyz.emplace_back(float(x), float(y), float(z));
  return c;
}

// Matches of `n` points seen by camera T (in front, inside K's image), exact pixels.
void add_matches(const Pose& T, const Intrinsics& K, int n, std::uint64_t seed, std::vector<Eigen::Vector2d>& pixels,
                 std::vector<Eigen::Vector3d>& points) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const Eigen::Matrix3d R_world_cam = T.R.transpose();
  const Eigen::Vector3d centre = -R_world_cam * T.t;
  for (int i = 0; i < n; ++i) {
    const double px = u(rng) * (K.width - 1), py = u(rng) * (K.height - 1), depth = 8 + 30 * u(rng);
    const Eigen::Vector3d ray((px - K.cx) / K.fx, (py - K.cy) / K.fy, 1);
    points.push_back(centre + R_world_cam * (ray * depth));
    pixels.emplace_back(px, py);
  }
}

TEST(CameraPrior, AttitudeOfAnalyticCameras) {
  for (double yaw : {-135.0, 0.0, 30.0, 90.0, 179.0})
    for (double pitch : {0.0, 15.0, 30.0, 60.0})
      for (double roll : {-20.0, 0.0, 7.0}) {
        const CameraAttitude a = camera_attitude(camera_at({1, 2, 7}, yaw, pitch, roll));
        EXPECT_NEAR(a.heading_deg, yaw, 1e-9) << yaw << " " << pitch << " " << roll;
        EXPECT_NEAR(a.pitch_deg, pitch, 1e-9);
        EXPECT_NEAR(a.roll_deg, roll, 1e-9);
      }
  EXPECT_NEAR(std::abs(camera_attitude(camera_at({0, 0, 7}, 10, 20, 180)).roll_deg), 180, 1e-9);
}

TEST(CameraPrior, GroundHeightIsTheLowSurfaceUnderThePosition) {
  PointCloud map = flat_ground(2.0);
  // A 4 m box (a parked van) on the ground around (10, 10): the ground under it is still 2 m.
  for (double x = 9; x <= 11; x += 0.5)
    for (double y = 9; y <= 11; y += 0.5) map.xyz.emplace_back(float(x), float(y), 6.f);
  const GroundHeight g(map);
  ASSERT_TRUE(g.at(0, 0).has_value());
  EXPECT_NEAR(*g.at(0, 0), 2.0, 1e-6);
  EXPECT_NEAR(*g.at(10, 10), 2.0, 1e-6);
  EXPECT_FALSE(g.at(200, 0).has_value()) << "no map point within the radius";
  EXPECT_TRUE(g.at(44, 0).has_value()) << "4 m outside the map's edge is still within the 6 m radius";
  EXPECT_FALSE(GroundHeight(PointCloud{}).at(0, 0).has_value());
  EXPECT_THROW(GroundHeight(map, 0.0), Error);
}

TEST(CameraPrior, ViolationsNameTheAngleOrHeight) {
  const CameraPrior prior;
  const GroundHeight ground(flat_ground(0.0));
  EXPECT_EQ(camera_prior_violation(prior, camera_at({0, 0, 7}, 45, 20), &ground), "");
  EXPECT_NE(camera_prior_violation(prior, camera_at({0, 0, 7}, 45, 20, 25), &ground).find("rolled 25"),
            std::string::npos);
  EXPECT_NE(camera_prior_violation(prior, camera_at({0, 0, 7}, 45, 20, 180), &ground).find("rolled"),
            std::string::npos);
  EXPECT_NE(camera_prior_violation(prior, camera_at({0, 0, 7}, 45, -20), &ground).find("pitched -20"),
            std::string::npos);
  EXPECT_NE(camera_prior_violation(prior, camera_at({0, 0, -3}, 45, 20), &ground).find("-3 m above the ground"),
            std::string::npos);
  EXPECT_NE(camera_prior_violation(prior, camera_at({0, 0, 50}, 45, 20), &ground).find("50 m above"),
            std::string::npos);
  EXPECT_EQ(camera_prior_violation(prior, camera_at({0, 0, 50}, 45, 20), nullptr), "") << "no ground: no height check";
  CameraPrior off;
  off.enabled = false;
  EXPECT_EQ(camera_prior_violation(off, camera_at({0, 0, -3}, 45, -20, 180), &ground), "");
}

TEST(CameraPrior, BadValuesAreAClearError) {
  CameraPrior p;
  p.min_height = 10, p.max_height = 3;
  EXPECT_THROW(check_camera_prior(p), Error);
  p = {};
  p.max_roll_deg = std::nan("");
  EXPECT_THROW(check_camera_prior(p), Error);
  p = {};
  p.min_pitch_deg = -100;
  EXPECT_THROW(check_camera_prior(p), Error);
  EXPECT_NO_THROW(check_camera_prior(CameraPrior{}));
}

// 18 matches of the true, upright camera and 40 of a pose the prior excludes: the plain RANSAC
// takes the excluded one (more support), the prior the true one.
void expect_prior_picks_the_true_camera(const Pose& truth, const Pose& excluded, const char* what) {
  const Intrinsics K = Intrinsics::from_hfov(512, 288, 90 * kRad);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  add_matches(truth, K, 18, 1, pixels, points);
  add_matches(excluded, K, 40, 2, pixels, points);
  const GroundHeight ground(flat_ground(0.0, 80));
  const CameraPrior prior;
  PnpOptions plain;
  plain.reprojection_threshold = 3;
  plain.seed = 3;
  const PoseEstimate wrong = estimate_pose(pixels, points, K, plain);
  ASSERT_TRUE(wrong.ok());
  EXPECT_GE(wrong.inlier_count(), 40u) << what;
  EXPECT_FALSE(camera_prior_violation(prior, wrong.T_cam_world, &ground).empty()) << what << ": plain RANSAC";
  PnpOptions with_prior = plain;
  with_prior.admissible = [&](const Pose& T) { return camera_prior_violation(prior, T, &ground).empty(); };
  const PoseEstimate right = estimate_pose(pixels, points, K, with_prior);
  ASSERT_TRUE(right.ok()) << what;
  EXPECT_EQ(right.inlier_count(), 18u) << what;
  EXPECT_LT((right.centre - (-truth.R.transpose() * truth.t)).norm(), 1e-3) << what;
  EXPECT_EQ(camera_prior_violation(prior, right.T_cam_world, &ground), "") << what;
}

TEST(CameraPrior, RansacRejectsAnUpsideDownPose) {
  expect_prior_picks_the_true_camera(camera_at({0, 0, 7}, 30, 20), camera_at({5, -3, 7}, 200, 20, 180), "upside down");
}

TEST(CameraPrior, RansacRejectsAnUndergroundPose) {
  expect_prior_picks_the_true_camera(camera_at({0, 0, 7}, 30, 20), camera_at({4, 6, -6}, 120, 20), "underground");
}

TEST(CameraPrior, RansacRejectsAMirroredSkyPose) {
  // Looking up at 40 deg: the pose a flipped solution of ground points gives.
  expect_prior_picks_the_true_camera(camera_at({0, 0, 7}, 30, 20), camera_at({-4, 2, 9}, -60, -40), "looking up");
}

TEST(PoseHypotheses, KeepTheBestPoseOfEachHeading) {
  // Two cameras at one position facing two arms 90 deg apart: 40 matches support one, 25 the
  // other. estimate_pose sees only the first; the hypotheses hold both, the first first.
  const Intrinsics K = Intrinsics::from_hfov(512, 288, 90 * kRad);
  const Pose a = camera_at({0, 0, 7}, 10, 20), b = camera_at({0.5, 0, 7}, 100, 25);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  add_matches(a, K, 40, 11, pixels, points);
  add_matches(b, K, 25, 12, pixels, points);
  PnpOptions o;
  o.reprojection_threshold = 3;
  const std::vector<PoseEstimate> h = estimate_pose_hypotheses(pixels, points, K, o);
  ASSERT_GE(h.size(), 2u);
  EXPECT_NEAR(camera_attitude(h[0].T_cam_world).heading_deg, 10, 0.01);
  EXPECT_EQ(h[0].inlier_count(), 40u);
  EXPECT_NEAR(camera_attitude(h[1].T_cam_world).heading_deg, 100, 0.01);
  EXPECT_EQ(h[1].inlier_count(), 25u);
  for (std::size_t i = 0; i < h.size(); ++i)
    for (std::size_t k = i + 1; k < h.size(); ++k) {
      const double d =
          std::abs(camera_attitude(h[i].T_cam_world).heading_deg - camera_attitude(h[k].T_cam_world).heading_deg);
      EXPECT_GE(std::min(d, 360 - d), HypothesisOptions{}.min_heading_separation_deg);
    }
  // Judged on all the matches from a start near b, b is recovered exactly.
  Pose start = b;
  start.t += Eigen::Vector3d(0.05, -0.03, 0.02);
  const PoseEstimate on_all = pose_on_matches(start, pixels, points, K, o);
  ASSERT_TRUE(on_all.ok());
  EXPECT_EQ(on_all.inlier_count(), 25u);
  EXPECT_LT((on_all.centre - Eigen::Vector3d(0.5, 0, 7)).norm(), 1e-4);
}

}  // namespace
}  // namespace trafficloc
