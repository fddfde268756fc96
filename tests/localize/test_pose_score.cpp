// The dense pose score against hand-computed values: evidence built from a known camera scores
// that camera exactly (every group in the image on its patch), and a camera facing another arm
// of the scene scores lower on both terms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/localize/pose_score.hpp"

namespace trafficloc::localize {
namespace {

Pose looking_along(double yaw_deg) {
  // Camera at (0, 0, 7) looking along yaw, 20 deg down (rows: right, down, forward).
  const double y = yaw_deg * std::numbers::pi / 180, p = 20 * std::numbers::pi / 180;
  const Eigen::Vector3d f(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), -std::sin(p));
  const Eigen::Vector3d r(std::sin(y), -std::cos(y), 0);
  Pose T;
  T.R.row(0) = r;
  T.R.row(1) = f.cross(r);
  T.R.row(2) = f;
  T.t = -T.R * Eigen::Vector3d(0, 0, 7);
  return T;
}

struct Scene {
  Intrinsics K = Intrinsics::from_hfov(512, 288, std::numbers::pi / 2);
  PatchGrid grid{16, 32, 18};
  TileEvidence tile;
  int in_image = 0;
};

// Groups all around the camera; the network's evidence is what the true camera sees: in-frustum
// 0.9 for groups in its image (0.1 otherwise), all of a group's patch probability on its patch.
Scene scene_seen_from(const Pose& truth) {
  Scene s;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-40, 40);
  for (int g = 0; g < 400; ++g) {
    const Eigen::Vector3d X(u(rng), u(rng), 0.1 * (u(rng) + 40));
    s.tile.centres.push_back(X);
    std::vector<float> row(std::size_t(s.grid.count()), 0.f);
    const Eigen::Vector3d x = truth * X;
    bool seen = false;
    if (x.z() > 0.5) {
      const Eigen::Vector2i q = s.grid.patch_of({s.K.fx * x.x() / x.z() + s.K.cx, s.K.fy * x.y() / x.z() + s.K.cy});
      if (s.grid.contains(q)) {
        seen = true;
        row[std::size_t(s.grid.index(q.x(), q.y()))] = 1.f;
      }
    }
    if (!seen) row[0] = 1.f;  // somewhere: its probability must sum to one
    s.in_image += seen;
    s.tile.in_frustum.push_back(seen ? 0.9f : 0.1f);
    s.tile.patch_probability.insert(s.tile.patch_probability.end(), row.begin(), row.end());
  }
  return s;
}

TEST(PoseScore, TheTrueCameraScoresEveryGroupOnItsPatch) {
  const Pose truth = looking_along(30);
  const Scene s = scene_seen_from(truth);
  ASSERT_GT(s.in_image, 40);
  PoseScoreOptions o;
  o.frustum_weight = 0.5;
  const PoseScore at_truth = score_pose({s.tile}, truth, s.K, s.grid, o, 10);
  EXPECT_EQ(at_truth.groups_in_image, s.in_image);
  EXPECT_NEAR(at_truth.similarity, s.in_image, 1e-4);  // each group's whole mass in its 3x3
  EXPECT_NEAR(at_truth.frustum, (400 - s.in_image) * std::log(0.9), 1e-3);  // only groups it leaves out
  EXPECT_NEAR(at_truth.coverage, 0.9 * s.in_image / (0.9 * s.in_image + 0.1 * (400 - s.in_image)), 1e-5);
  EXPECT_EQ(at_truth.inliers, 10);
  EXPECT_NEAR(at_truth.total, at_truth.similarity / at_truth.groups_in_image * 10 + 0.5 * at_truth.frustum, 1e-9);
  for (double other : {120.0, 210.0, -60.0}) {
    const PoseScore wrong = score_pose({s.tile}, looking_along(other), s.K, s.grid, o, 10);
    EXPECT_LT(wrong.similarity, 0.2 * at_truth.similarity) << other;
    EXPECT_LT(wrong.frustum, at_truth.frustum - 10) << other;
    EXPECT_LT(wrong.coverage, 0.5 * at_truth.coverage) << other;
    EXPECT_LT(wrong.total, at_truth.total) << other;
  }
}

TEST(PoseScore, EvidenceOfAnotherGridIsRefused) {
  Scene s = scene_seen_from(looking_along(0));
  s.tile.patch_probability.pop_back();
  EXPECT_THROW(score_pose({s.tile}, looking_along(0), s.K, s.grid), Error);
}

}  // namespace
}  // namespace trafficloc::localize
