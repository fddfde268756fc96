// Dense matches, as a dense map gives: tens of thousands of correct 2D-3D matches plus as many
// outliers (50 %) or nine times as many (90 %). The known pose of the synthetic problem is the
// reference; with so many matches the least-squares pose on the correct matches is within a few
// thousandths of a degree and a few millimetres of it, and the robust estimate must get there too.
#include <gtest/gtest.h>

#include <numeric>

#include "trafficloc/pose/focal_search.hpp"
#include "trafficloc/pose/metrics.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"
#include "trafficloc/pose/refine.hpp"
#include "trafficloc/pose/synthetic.hpp"

namespace trafficloc {
namespace {

std::vector<std::uint32_t> true_matches(const SyntheticPnpProblem& p) {
  std::vector<std::uint32_t> in;
  for (std::uint32_t i = 0; i < p.is_inlier.size(); ++i)
    if (p.is_inlier[i]) in.push_back(i);
  return in;
}

struct DenseCase {
  int matches;
  double outliers, noise;
  std::uint64_t seed;
  double max_rre_deg, max_rte_m;
  double to_ls_deg, to_ls_m;  // from the least-squares pose: the chance outliers' pull
};

class DensePnp : public ::testing::TestWithParam<DenseCase> {};

TEST_P(DensePnp, ReachesTheLeastSquaresPoseOfTheCorrectMatches) {
  const DenseCase c = GetParam();
  const auto p = make_synthetic_pnp_problem(
      {.matches = c.matches, .outlier_ratio = c.outliers, .pixel_noise = c.noise}, c.seed);
  const PoseEstimate e = estimate_pose(p.pixels, p.points, p.K, {.seed = c.seed});
  ASSERT_TRUE(e.ok()) << e.reason;
  const PoseErrors err = pose_errors(p.T_cam_world, e.T_cam_world);
  EXPECT_LT(err.rre_geodesic_deg, c.max_rre_deg);
  EXPECT_LT(err.rte_m, c.max_rte_m);
  // The least-squares pose on exactly the correct matches, from the true pose: the estimate is
  // that optimum up to the few outliers that land within the threshold by chance.
  const auto truth = true_matches(p);
  const RefineResult ls = refine_pose_lm(p.pixels, p.points, truth, p.K, p.T_cam_world);
  ASSERT_TRUE(ls.converged);
  const PoseErrors to_ls = pose_errors(ls.T_cam_world, e.T_cam_world);
  EXPECT_LT(to_ls.rre_geodesic_deg, c.to_ls_deg);
  EXPECT_LT(to_ls.rte_m, c.to_ls_m);
  // Inliers: every correct match within the threshold and only a handful of chance outliers
  // (an outlier pixel lands within 8 px with probability ~1e-4).
  std::size_t correct = 0;
  for (auto i : e.inliers) correct += p.is_inlier[i];
  EXPECT_GE(correct, truth.size() * 999 / 1000);
  EXPECT_LE(e.inliers.size() - correct, std::size_t(c.matches * c.outliers * 5e-4) + 3);
}

INSTANTIATE_TEST_SUITE_P(
    Matches, DensePnp,
    ::testing::Values(DenseCase{40000, 0.5, 1.0, 1, 0.01, 0.005, 2e-4, 2e-4},
                      DenseCase{40000, 0.5, 2.0, 2, 0.01, 0.005, 2e-4, 2e-4},
                      // 3,000 correct matches among 30,000: a few chance outliers weigh more.
                      DenseCase{30000, 0.9, 1.0, 3, 0.02, 0.01, 2e-3, 1e-3}),
    [](const auto& info) {
      return "outliers" + std::to_string(int(100 * info.param.outliers)) + "_noise" +
             std::to_string(int(info.param.noise));
    });

TEST(DenseLm, IteratesToConvergenceFromAFarStart) {
  // 20,000 exact matches, a start 3 deg and 2 m off: the cap is far away, a tolerance stops LM,
  // and the pose is the true one to numerical precision.
  const auto p = make_synthetic_pnp_problem({.matches = 20000, .outlier_ratio = 0.0, .pixel_noise = 0.0}, 4);
  std::vector<std::uint32_t> all(p.points.size());
  std::iota(all.begin(), all.end(), 0u);
  Pose start = p.T_cam_world;
  start.R = Eigen::AngleAxisd(3.0 * 3.14159265358979323846 / 180, Eigen::Vector3d(0.3, 1, -0.2).normalized()) *
            start.R;
  start.t += Eigen::Vector3d(1.0, -1.5, 0.8);
  const RefineResult r = refine_pose_lm(p.pixels, p.points, all, p.K, start);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 100);
  EXPECT_LT(r.final_rms, 1e-6);
  EXPECT_LT(pose_errors(p.T_cam_world, r.T_cam_world).rre_geodesic_deg, 1e-7);
  EXPECT_LT(pose_errors(p.T_cam_world, r.T_cam_world).rte_m, 1e-7);
  // With a cap of 2 iterations it stops unconverged and says so.
  const RefineResult capped = refine_pose_lm(p.pixels, p.points, all, p.K, start, {.max_iterations = 2});
  EXPECT_FALSE(capped.converged);
  EXPECT_EQ(capped.iterations, 2);
  EXPECT_GT(capped.final_rms, r.final_rms);
}

TEST(DenseFocal, UnknownFocalOnDenseMatches) {
  SyntheticPnpOptions so{.matches = 20000, .outlier_ratio = 0.5, .pixel_noise = 1.0};
  so.K = Intrinsics::from_hfov(1920, 1080, 60 * 3.14159265358979323846 / 180);
  const auto p = make_synthetic_pnp_problem(so, 9);
  FocalSearchOptions fo;
  fo.pnp.seed = 9;
  fo.candidate_iterations = 200;
  const FocalEstimate f = estimate_pose_unknown_focal(p.pixels, p.points, 1920, 1080, fo);
  ASSERT_TRUE(f.pose.ok()) << f.pose.reason;
  EXPECT_NEAR(f.pose.focal / p.K.fx, 1.0, 1e-3);
  const PoseErrors err = pose_errors(p.T_cam_world, f.pose.T_cam_world);
  EXPECT_LT(err.rre_geodesic_deg, 0.02);
  EXPECT_LT(err.rte_m, 0.02);
}

}  // namespace
}  // namespace trafficloc
