#include <gtest/gtest.h>

#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/pose/focal_search.hpp"
#include "trafficloc/pose/metrics.hpp"
#include "trafficloc/pose/synthetic.hpp"

namespace trafficloc {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(UnknownFocal, RecoversFocalWithinTwoPercentAtHalfOutliers) {
  const double fovs[] = {35.0, 60.0, 90.0};
  std::uint64_t seed = 20;
  for (double fov : fovs) {
    SyntheticPnpOptions so{.matches = 1000, .outlier_ratio = 0.5, .pixel_noise = 1.0};
    so.K = Intrinsics::from_hfov(1920, 1080, fov * kDeg);
    const auto p = make_synthetic_pnp_problem(so, ++seed);
    FocalSearchOptions fo;
    fo.pnp.seed = seed;
    const FocalEstimate f = estimate_pose_unknown_focal(p.pixels, p.points, 1920, 1080, fo);
    ASSERT_TRUE(f.pose.ok()) << f.pose.reason;
    EXPECT_NEAR(f.pose.focal / p.K.fx, 1.0, 0.02) << "fov " << fov;
    EXPECT_EQ(f.support, f.pose.inliers.size());
    EXPECT_GE(f.support, 450u);
    EXPECT_EQ(f.candidates.size(), std::size_t(fo.candidates));
    const PoseErrors err = pose_errors(p.T_cam_world, f.pose.T_cam_world);
    EXPECT_LT(err.rre_euler_deg, 1.0) << "fov " << fov;
  }
}

TEST(UnknownFocal, BadRangeAndFewMatches) {
  const auto p = make_synthetic_pnp_problem({.matches = 3, .outlier_ratio = 0.0}, 1);
  EXPECT_EQ(estimate_pose_unknown_focal(p.pixels, p.points, 1920, 1080).pose.status,
            PoseStatus::too_few_matches);
  FocalSearchOptions bad;
  bad.min_hfov_deg = 100;
  bad.max_hfov_deg = 50;
  EXPECT_THROW(estimate_pose_unknown_focal(p.pixels, p.points, 1920, 1080, bad), Error);
}

// A camera narrower than the searched range (10 deg against 20-120): the joint refinement walks
// the focal towards the truth and out of the range; such a focal is not an estimate the search
// can stand behind, so the pose fails (it was returned as ok, with a 0.5 deg field of view on a
// 16-pixel image).
TEST(UnknownFocal, AFocalOutsideTheSearchedRangeIsNoPose) {
  SyntheticPnpOptions so{.matches = 400, .outlier_ratio = 0.0, .pixel_noise = 0.5};
  so.K = Intrinsics::from_hfov(1920, 1080, 10 * kDeg);
  const auto p = make_synthetic_pnp_problem(so, 5);
  const FocalEstimate f = estimate_pose_unknown_focal(p.pixels, p.points, 1920, 1080);
  if (f.pose.ok()) {
    const double hfov = 2 * std::atan(960 / f.pose.focal) / kDeg;
    EXPECT_GE(hfov, 20.0);
    EXPECT_LE(hfov, 120.0);
  } else {
    EXPECT_NE(f.pose.reason.find("outside the searched"), std::string::npos) << f.pose.reason;
  }
  // Inside the range the same problem is solved.
  so.K = Intrinsics::from_hfov(1920, 1080, 40 * kDeg);
  const auto q = make_synthetic_pnp_problem(so, 5);
  EXPECT_TRUE(estimate_pose_unknown_focal(q.pixels, q.points, 1920, 1080).pose.ok());
}

}  // namespace
}  // namespace trafficloc
