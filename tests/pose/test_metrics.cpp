#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "trafficloc/core/error.hpp"

#include "trafficloc/pose/metrics.hpp"
#include "trafficloc/pose/results_table.hpp"

namespace trafficloc {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::Matrix3d rot(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg * kDeg, axis.normalized()).toRotationMatrix();
}

TEST(Metrics, Identity) {
  Pose T;
  T.R = rot(33, {1, 2, 3});
  T.t = {1, -2, 3};
  const PoseErrors e = pose_errors(T, T);
  EXPECT_NEAR(e.rre_euler_deg, 0, 1e-9);
  EXPECT_NEAR(e.rre_geodesic_deg, 0, 1e-5);
  EXPECT_NEAR(e.rte_m, 0, 1e-12);
  EXPECT_NEAR(e.centre_error_m, 0, 1e-12);
}

TEST(Metrics, PureTenDegreeYaw) {
  Pose gt, pred;
  gt.t = pred.t = {10, 0, 0};
  pred.R = rot(10, {0, 0, 1});
  const PoseErrors e = pose_errors(gt, pred);
  EXPECT_NEAR(e.rre_euler_deg, 10.0, 1e-9);
  EXPECT_NEAR(e.rre_geodesic_deg, 10.0, 1e-9);
  EXPECT_NEAR(e.rte_m, 0.0, 1e-12);
  // Same t, rotated R: the centres -R^T t are 10 m from the origin, 10 deg apart.
  EXPECT_NEAR(e.centre_error_m, 2 * 10 * std::sin(5 * kDeg), 1e-9);
}

TEST(Metrics, EulerSumOfAComposedRotation) {
  // R = Rz(5) Ry(-4) Rx(3): the Euler sum is 12 deg; the geodesic angle is smaller.
  Pose gt, pred;
  gt.R = rot(20, {0, 1, 1});
  pred.R = gt.R * (rot(5, {0, 0, 1}) * rot(-4, {0, 1, 0}) * rot(3, {1, 0, 0}));
  const PoseErrors e = pose_errors(gt, pred);
  EXPECT_NEAR(e.rre_euler_deg, 12.0, 1e-9);
  EXPECT_LT(e.rre_geodesic_deg, 12.0);
  EXPECT_GT(e.rre_geodesic_deg, 5.0);
  const Eigen::Vector3d a = euler_xyz(rot(5, {0, 0, 1}) * rot(-4, {0, 1, 0}) * rot(3, {1, 0, 0}));
  EXPECT_NEAR(a.x(), 3 * kDeg, 1e-12);
  EXPECT_NEAR(a.y(), -4 * kDeg, 1e-12);
  EXPECT_NEAR(a.z(), 5 * kDeg, 1e-12);
}

TEST(Metrics, KnownTranslation) {
  Pose gt, pred;
  gt.t = {1, 2, 3};
  pred.t = gt.t + Eigen::Vector3d(3, 4, 0);
  const PoseErrors e = pose_errors(gt, pred);
  EXPECT_NEAR(e.rte_m, 5.0, 1e-12);
  EXPECT_NEAR(e.centre_error_m, 5.0, 1e-12);
  EXPECT_NEAR(e.rre_euler_deg, 0.0, 1e-12);
}

TEST(Metrics, SplitSummaryRecallBucketsAndTables) {
  std::vector<std::optional<PoseErrors>> errs = {
      PoseErrors{0.5, 0.4, 0.05, 0.06},  // in every bucket
      PoseErrors{1.5, 1.2, 0.2, 0.2},    // 2/0.25 and 5/1
      PoseErrors{4.0, 3.0, 3.0, 3.0},    // registered (RR) only
      PoseErrors{12.0, 9.0, 1.0, 1.0},   // RRE too large
      std::nullopt,                      // failed
  };
  const SplitSummary s = summarise_split("test_T1", errs);
  EXPECT_EQ(s.images, 5);
  EXPECT_EQ(s.failures, 1);
  EXPECT_DOUBLE_EQ(s.registration_recall, 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(s.rre_euler_deg.median, (1.5 + 4.0) / 2);
  EXPECT_DOUBLE_EQ(s.rte_m.mean, (0.05 + 0.2 + 3.0 + 1.0) / 4);
  ASSERT_EQ(s.bucket_fraction.size(), 3u);
  EXPECT_DOUBLE_EQ(s.bucket_fraction[0], 1.0 / 5);
  EXPECT_DOUBLE_EQ(s.bucket_fraction[1], 2.0 / 5);
  EXPECT_DOUBLE_EQ(s.bucket_fraction[2], 2.0 / 5);
  const SplitSummary loose = summarise_split("loose", errs, {.max_rre_deg = 15, .max_rte_m = 5});
  EXPECT_DOUBLE_EQ(loose.registration_recall, 4.0 / 5.0);

  const std::string md = results_table_markdown({s, loose});
  EXPECT_NE(md.find("| test_T1 | 5 | 1 | 60.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| loose | 5 | 1 | 80.0 |"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(results_table_json({s, loose}));
  ASSERT_EQ(j["splits"].size(), 2u);
  EXPECT_EQ(j["splits"][0]["split"], "test_T1");
  EXPECT_DOUBLE_EQ(j["splits"][0]["registration_recall"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["splits"][0]["rte_m"]["median"].get<double>(), (0.2 + 1.0) / 2);
  EXPECT_EQ(j["splits"][0]["accuracy_buckets"].size(), 3u);
  EXPECT_THROW(write_results_table("/nonexistent-dir/x.md", {s}), Error);
  EXPECT_THROW(write_results_table("table.txt", {s}), Error);
}

}  // namespace
}  // namespace trafficloc
