#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <limits>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/pose/metrics.hpp"
#include "trafficloc/pose/multi_tile.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"
#include "trafficloc/pose/refine.hpp"
#include "trafficloc/pose/synthetic.hpp"

namespace trafficloc {
namespace {

struct Sweep {
  double noise, outliers, max_rre_deg, max_rte_m;
};

class PnpRecovers : public ::testing::TestWithParam<PnpEstimator> {};

TEST_P(PnpRecovers, OnePixelNoiseHalfOutliers) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const auto p = make_synthetic_pnp_problem({.matches = 1000, .outlier_ratio = 0.5,
                                               .pixel_noise = 1.0},
                                              seed);
    PnpOptions o;
    o.estimator = GetParam();
    o.seed = seed;
    const PoseEstimate e = estimate_pose(p.pixels, p.points, p.K, o);
    ASSERT_TRUE(e.ok()) << e.reason;
    const PoseErrors err = pose_errors(p.T_cam_world, e.T_cam_world);
    EXPECT_LT(err.rre_euler_deg, 0.5) << "seed " << seed;
    EXPECT_LT(err.rte_m, 0.05) << "seed " << seed;
    // Inliers: nearly all true matches, few false ones.
    int true_in = 0;
    for (auto i : e.inliers) true_in += p.is_inlier[i];
    EXPECT_GE(true_in, 490);
    EXPECT_LE(int(e.inliers.size()) - true_in, 10);
    EXPECT_LT(e.reprojection.median, 2.0);
    EXPECT_NEAR(e.centre.x(), p.T_cam_world.centre().x(), 0.05);
    EXPECT_TRUE(e.q_cam_world.toRotationMatrix().isApprox(e.T_cam_world.R, 1e-9));
  }
}

INSTANTIATE_TEST_SUITE_P(Estimators, PnpRecovers,
                         ::testing::Values(PnpEstimator::lo_ransac, PnpEstimator::opencv_epnp));

TEST(Pnp, NoiseAndOutlierSweep) {
  const Sweep cases[] = {{0.5, 0.0, 0.1, 0.05}, {2.0, 0.0, 0.3, 0.1},  {1.0, 0.3, 0.3, 0.1},
                         {2.0, 0.6, 0.5, 0.2},  {1.0, 0.8, 0.5, 0.2},  {1.0, 0.9, 1.0, 0.3},
                         {2.0, 0.9, 2.0, 0.5}};
  std::uint64_t seed = 100;
  for (const Sweep& c : cases) {
    const auto p = make_synthetic_pnp_problem(
        {.matches = 1000, .outlier_ratio = c.outliers, .pixel_noise = c.noise}, ++seed);
    PnpOptions o;
    o.seed = seed;
    const PoseEstimate e = estimate_pose(p.pixels, p.points, p.K, o);
    ASSERT_TRUE(e.ok()) << "noise " << c.noise << " outliers " << c.outliers << ": " << e.reason;
    const PoseErrors err = pose_errors(p.T_cam_world, e.T_cam_world);
    EXPECT_LT(err.rre_euler_deg, c.max_rre_deg) << "noise " << c.noise << " outliers " << c.outliers;
    EXPECT_LT(err.rte_m, c.max_rte_m) << "noise " << c.noise << " outliers " << c.outliers;
  }
}

TEST(Pnp, LevenbergMarquardtMatchesOpenCvRefinement) {
  // estimate_pose's final refinement and LM from a perturbed start minimise the same cost on
  // the same (all-inlier) matches: both must reach the same minimum.
  const auto p = make_synthetic_pnp_problem({.matches = 300, .outlier_ratio = 0.0,
                                             .pixel_noise = 1.5},
                                            7);
  std::vector<std::uint32_t> all(p.points.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  const PoseEstimate e = estimate_pose(p.pixels, p.points, p.K, {.reprojection_threshold = 20});
  ASSERT_TRUE(e.ok());
  ASSERT_EQ(e.inliers.size(), all.size());
  Pose start = p.T_cam_world;
  start.R = Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, -2, 0.5).normalized()) * start.R;
  start.t += Eigen::Vector3d(0.3, -0.2, 0.5);
  const RefineResult r = refine_pose_lm(p.pixels, p.points, all, p.K, start);
  EXPECT_LT(r.final_rms, r.initial_rms);
  const PoseErrors d = pose_errors(e.T_cam_world, r.T_cam_world);
  EXPECT_LT(d.rre_geodesic_deg, 1e-5);
  EXPECT_LT(d.rte_m, 1e-5);
  // At the minimum the RMS is about the noise level (sqrt(2) * 1.5 px for 2D residuals).
  EXPECT_NEAR(r.final_rms, std::sqrt(2.0) * 1.5, 0.3);
}

TEST(Pnp, DegenerateInputIsReported) {
  const auto p = make_synthetic_pnp_problem({.matches = 50, .outlier_ratio = 0.0}, 3);
  // Fewer than 4 matches.
  std::vector<Eigen::Vector2d> px3(p.pixels.begin(), p.pixels.begin() + 3);
  std::vector<Eigen::Vector3d> pt3(p.points.begin(), p.points.begin() + 3);
  const PoseEstimate few = estimate_pose(px3, pt3, p.K);
  EXPECT_EQ(few.status, PoseStatus::too_few_matches);
  EXPECT_FALSE(few.reason.empty());
  // Collinear 3D points.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.push_back(Eigen::Vector3d(1, 2, 3) * (i * 0.5) + Eigen::Vector3d(0, 0, 20));
  const PoseEstimate col = estimate_pose(p.pixels, line, p.K);
  EXPECT_EQ(col.status, PoseStatus::degenerate);
  EXPECT_NE(col.reason.find("collinear"), std::string::npos);
  // All outliers: no consensus.
  const auto junk = make_synthetic_pnp_problem({.matches = 200, .outlier_ratio = 1.0}, 4);
  const PoseEstimate none = estimate_pose(junk.pixels, junk.points, junk.K,
                                          {.reprojection_threshold = 2.0, .max_iterations = 500});
  EXPECT_FALSE(none.ok());
  // NaN and mismatched sizes are errors.
  auto nan_points = p.points;
  nan_points[5].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(estimate_pose(p.pixels, nan_points, p.K), Error);
  auto nan_pixels = p.pixels;
  nan_pixels[1].x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(estimate_pose(nan_pixels, p.points, p.K), Error);
  EXPECT_THROW(estimate_pose(px3, p.points, p.K), Error);
  EXPECT_THROW(estimate_pose(p.pixels, p.points, Intrinsics{}), Error);
}

TEST(Pnp, MultiTileSolvesPerTileThenOnTheUnionOfInliers) {
  const auto p = make_synthetic_pnp_problem({.matches = 900, .outlier_ratio = 0.4}, 11);
  const auto junk = make_synthetic_pnp_problem({.matches = 200, .outlier_ratio = 1.0}, 12);
  std::vector<TileMatches> tiles(3);
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    tiles[i % 2].pixels.push_back(p.pixels[i]);
    tiles[i % 2].points.push_back(p.points[i]);
  }
  tiles[2].pixels = junk.pixels;  // a tile that sees nothing useful
  tiles[2].points = junk.points;
  const auto r = estimate_pose_multi_tile(tiles, p.K, {.reprojection_threshold = 4.0});
  ASSERT_EQ(r.per_tile.size(), 3u);
  EXPECT_TRUE(r.per_tile[0].ok());
  EXPECT_TRUE(r.per_tile[1].ok());
  ASSERT_TRUE(r.overall.ok()) << r.overall.reason;
  const PoseErrors err = pose_errors(p.T_cam_world, r.overall.T_cam_world);
  EXPECT_LT(err.rre_euler_deg, 0.3);
  EXPECT_LT(err.rte_m, 0.05);
  ASSERT_EQ(r.overall_inliers.size(), r.overall.inliers.size());
  int true_in = 0;
  for (const auto& m : r.overall_inliers) {
    ASSERT_LT(m.tile, 2u);  // the useless tile contributes no inlier
    true_in += p.is_inlier[m.match * 2 + m.tile];
  }
  EXPECT_GE(true_in, 520);
}

TEST(Pnp, MultiTileFallsBackToEveryMatchWhenNoTileYieldsAPose) {
  // 16 tiles of 3 matches each: no tile can be solved on its own (a pose needs 4), so the final
  // solve must run on all 48 matches, 12 of them wrong, and still find the pose.
  const auto p = make_synthetic_pnp_problem({.matches = 48, .outlier_ratio = 0.25, .pixel_noise = 0.5}, 21);
  std::vector<TileMatches> tiles(16);
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    tiles[i / 3].pixels.push_back(p.pixels[i]);
    tiles[i / 3].points.push_back(p.points[i]);
  }
  const auto r = estimate_pose_multi_tile(tiles, p.K, {.reprojection_threshold = 4.0, .seed = 5});
  ASSERT_EQ(r.per_tile.size(), tiles.size());
  for (const auto& e : r.per_tile) EXPECT_EQ(e.status, PoseStatus::too_few_matches);
  // Every match of every tile, in tile order.
  ASSERT_EQ(r.overall_matches.size(), p.points.size());
  for (std::uint32_t k = 0; k < r.overall_matches.size(); ++k)
    EXPECT_EQ(r.overall_matches[k], (MatchRef{k / 3, k % 3}));
  ASSERT_TRUE(r.overall.ok()) << r.overall.reason;
  const PoseErrors err = pose_errors(p.T_cam_world, r.overall.T_cam_world);
  EXPECT_LT(err.rre_geodesic_deg, 0.2);
  EXPECT_LT(err.rte_m, 0.2);
  // The inliers are the true matches, mapped back to their tiles.
  ASSERT_EQ(r.overall_inliers.size(), r.overall.inliers.size());
  std::size_t true_in = 0;
  for (std::size_t k = 0; k < r.overall_inliers.size(); ++k) {
    const MatchRef m = r.overall_inliers[k];
    EXPECT_EQ(m, r.overall_matches[r.overall.inliers[k]]);
    true_in += p.is_inlier[m.tile * 3 + m.match];
  }
  EXPECT_EQ(true_in, 36u);
  EXPECT_EQ(r.overall_inliers.size(), 36u);

  // Tiles that are all wrong: the fallback runs too, and the failure is reported, not thrown.
  const auto junk = make_synthetic_pnp_problem({.matches = 60, .outlier_ratio = 1.0}, 22);
  std::vector<TileMatches> bad(20);
  for (std::size_t i = 0; i < junk.points.size(); ++i) {
    bad[i / 3].pixels.push_back(junk.pixels[i]);
    bad[i / 3].points.push_back(junk.points[i]);
  }
  const auto f = estimate_pose_multi_tile(bad, junk.K, {.reprojection_threshold = 2.0, .max_iterations = 500});
  EXPECT_EQ(f.overall_matches.size(), junk.points.size());
  EXPECT_FALSE(f.overall.ok());
  EXPECT_FALSE(f.overall.reason.empty());
}

TEST(Pnp, MultiTileFinalSolveTakesOnlyTheTilesThatAgree) {
  // Tiles 0 and 1 see the true camera; tile 2 is consistent with another pose (a repeated
  // structure elsewhere in the map): its inliers must stay out of the final solve.
  const auto p = make_synthetic_pnp_problem({.matches = 600, .outlier_ratio = 0.3, .pixel_noise = 0.5}, 31);
  const auto other = make_synthetic_pnp_problem({.matches = 150, .outlier_ratio = 0.0, .pixel_noise = 0.5, .K = p.K}, 32);
  std::vector<TileMatches> tiles(3);
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    tiles[i % 2].pixels.push_back(p.pixels[i]);
    tiles[i % 2].points.push_back(p.points[i]);
  }
  tiles[2].pixels = other.pixels;
  tiles[2].points = other.points;
  const PnpOptions o{.reprojection_threshold = 4.0, .seed = 3};
  const auto agreeing = estimate_pose_multi_tile(tiles, p.K, o, FinalSolve::agreeing_tiles);
  const auto all = estimate_pose_multi_tile(tiles, p.K, o, FinalSolve::all_tiles);
  ASSERT_TRUE(agreeing.per_tile[2].ok());
  EXPECT_LT(pose_errors(other.T_cam_world, agreeing.per_tile[2].T_cam_world).rte_m, 0.1);  // its own pose
  for (const auto& m : agreeing.overall_matches) EXPECT_LT(m.tile, 2u);
  EXPECT_TRUE(std::any_of(all.overall_matches.begin(), all.overall_matches.end(), [](const MatchRef& m) { return m.tile == 2; }));
  for (const auto* r : {&agreeing, &all}) {
    ASSERT_TRUE(r->overall.ok());
    const PoseErrors err = pose_errors(p.T_cam_world, r->overall.T_cam_world);
    EXPECT_LT(err.rre_euler_deg, 0.3);
    EXPECT_LT(err.rte_m, 0.05);
  }
}

TEST(Pnp, MatchQualityOrdersTheSamplesAndFindsThePoseOnASmallBudget) {
  // 95 % outliers and 500 iterations: a uniform sample is all-inlier with probability 1.25e-4,
  // so uniform sampling mostly misses the pose. The true matches carry higher (noisy)
  // qualities, as the network's confidences do, and PROSAC tries them first.
  int uniform_found = 0;
  std::vector<float> quality;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const auto p = make_synthetic_pnp_problem({.matches = 1000, .outlier_ratio = 0.95, .pixel_noise = 1.0}, 40 + seed);
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> noise(0, 0.3f);
    quality.clear();
    for (auto in : p.is_inlier) quality.push_back((in ? 1.f : 0.f) + noise(rng));
    const PnpOptions o{.reprojection_threshold = 4.0, .max_iterations = 500, .seed = seed};
    const PoseEstimate uniform = estimate_pose(p.pixels, p.points, p.K, o);
    const PoseEstimate prosac = estimate_pose(p.pixels, p.points, p.K, o, quality);
    uniform_found += uniform.ok() && pose_errors(p.T_cam_world, uniform.T_cam_world).rte_m < 0.5;
    ASSERT_TRUE(prosac.ok()) << "seed " << seed << ": " << prosac.reason;
    EXPECT_LT(pose_errors(p.T_cam_world, prosac.T_cam_world).rre_euler_deg, 0.5) << "seed " << seed;
    EXPECT_LT(pose_errors(p.T_cam_world, prosac.T_cam_world).rte_m, 0.1) << "seed " << seed;
  }
  EXPECT_LE(uniform_found, 2);
  const auto p = make_synthetic_pnp_problem({.matches = 1000, .outlier_ratio = 0.95, .pixel_noise = 1.0}, 45);
  const PnpOptions o{.reprojection_threshold = 4.0, .max_iterations = 500};
  quality.pop_back();
  EXPECT_THROW(estimate_pose(p.pixels, p.points, p.K, o, quality), Error);
  quality.push_back(std::numeric_limits<float>::quiet_NaN());
  EXPECT_THROW(estimate_pose(p.pixels, p.points, p.K, o, quality), Error);
}

TEST(Pnp, PlanarGroundSeenByATrafficCamera) {
  // Every 3D point on the road plane z = 0, camera 7 m up pitched down 20 deg: the common case
  // at intersections, and a degenerate one for some PnP solvers.
  const Intrinsics K = Intrinsics::from_hfov(1920, 1080, 90 * 3.14159265358979323846 / 180);
  const double pitch = 20 * 3.14159265358979323846 / 180;
  // Camera axes in the world: x right = world x, z forward = (0, cos, -sin), y down = z cross x.
  Eigen::Matrix3d R_world_cam;
  R_world_cam.col(0) = Eigen::Vector3d(1, 0, 0);
  R_world_cam.col(2) = Eigen::Vector3d(0, std::cos(pitch), -std::sin(pitch));
  R_world_cam.col(1) = R_world_cam.col(2).cross(R_world_cam.col(0));
  Pose T_world_cam{R_world_cam, Eigen::Vector3d(3, -4, 7)};
  const Pose T = T_world_cam.inverse();
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  std::vector<int> truth;
  while (points.size() < 600) {
    const Eigen::Vector3d X(3 + 80 * (u(rng) - 0.5), -4 + 80 * u(rng), 0.0);
    const Eigen::Vector3d x = T * X;
    if (x.z() < 1) continue;
    const Eigen::Vector2d px(K.fx * x.x() / x.z() + K.cx, K.fy * x.y() / x.z() + K.cy);
    if (px.x() < 0 || px.x() > 1919 || px.y() < 0 || px.y() > 1079) continue;
    const bool outlier = points.size() % 2 == 0;
    pixels.push_back(outlier ? Eigen::Vector2d(1919 * u(rng), 1079 * u(rng))
                             : Eigen::Vector2d(px + Eigen::Vector2d(g(rng), g(rng))));
    points.push_back(X);
    truth.push_back(!outlier);
  }
  for (PnpEstimator est : {PnpEstimator::lo_ransac, PnpEstimator::opencv_epnp}) {
    const PoseEstimate e = estimate_pose(pixels, points, K, {.estimator = est, .seed = 3});
    ASSERT_TRUE(e.ok()) << e.reason;
    const PoseErrors err = pose_errors(T, e.T_cam_world);
    EXPECT_LT(err.rre_euler_deg, 0.5);
    EXPECT_LT(err.centre_error_m, 0.1);
  }
  // The focal is observable from a tilted plane too.
  FocalSearchOptions fo;
  fo.pnp.seed = 4;
  const FocalEstimate f = estimate_pose_unknown_focal(pixels, points, 1920, 1080, fo);
  ASSERT_TRUE(f.pose.ok()) << f.pose.reason;
  EXPECT_NEAR(f.pose.focal / K.fx, 1.0, 0.02);
  EXPECT_LT(pose_errors(T, f.pose.T_cam_world).centre_error_m, 0.3);
}

TEST(Pnp, MultiTileWithUnknownFocal) {
  SyntheticPnpOptions so{.matches = 800, .outlier_ratio = 0.5};
  so.K = Intrinsics::from_hfov(1920, 1080, 50 * 3.14159265358979323846 / 180);
  const auto p = make_synthetic_pnp_problem(so, 31);
  std::vector<TileMatches> tiles(2);
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    tiles[i % 2].pixels.push_back(p.pixels[i]);
    tiles[i % 2].points.push_back(p.points[i]);
  }
  const auto r = estimate_pose_multi_tile_unknown_focal(tiles, 1920, 1080);
  ASSERT_TRUE(r.overall.ok()) << r.overall.reason;
  EXPECT_NEAR(r.overall.focal / p.K.fx, 1.0, 0.01);
  EXPECT_LT(pose_errors(p.T_cam_world, r.overall.T_cam_world).rre_euler_deg, 0.5);
  EXPECT_EQ(r.per_tile.size(), 2u);
  EXPECT_EQ(r.overall_inliers.size(), r.overall.inliers.size());
}

TEST(Pnp, JointFocalRefinementConvergesFromAWrongFocal) {
  // Noise-free matches: LM with the focal free must return the true focal and pose exactly.
  SyntheticPnpOptions so{.matches = 200, .outlier_ratio = 0.0, .pixel_noise = 0.0};
  const auto p = make_synthetic_pnp_problem(so, 8);
  std::vector<std::uint32_t> all(p.points.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  Intrinsics K = p.K;
  K.fx *= 1.06;
  K.fy *= 1.06;
  Pose start = p.T_cam_world;
  start.t += Eigen::Vector3d(0.2, -0.1, 0.4);
  const RefineResult r =
      refine_pose_lm(p.pixels, p.points, all, K, start, {.max_iterations = 100, .refine_focal = true});
  EXPECT_NEAR(r.K.fx / p.K.fx, 1.0, 1e-7);
  EXPECT_NEAR(r.K.fy / p.K.fy, 1.0, 1e-7);
  EXPECT_LT(r.final_rms, 1e-5);
  EXPECT_LT(pose_errors(p.T_cam_world, r.T_cam_world).rte_m, 1e-5);
  // With the focal held fixed at the wrong value the residual cannot vanish.
  const RefineResult fixed = refine_pose_lm(p.pixels, p.points, all, K, start);
  EXPECT_GT(fixed.final_rms, 1.0);
  EXPECT_DOUBLE_EQ(fixed.K.fx, K.fx);
}

}  // namespace
}  // namespace trafficloc
