#include "trafficloc/pose/p3p.hpp"

#include <gtest/gtest.h>

#include <random>

namespace trafficloc {
namespace {

TEST(P3P, TruePoseIsAmongTheSolutions) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int found = 0, trials = 500;
  for (int trial = 0; trial < trials; ++trial) {
    Pose T;
    T.R = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    T.t = Eigen::Vector3d(10 * u(rng), 10 * u(rng), 10 * u(rng));
    Eigen::Vector3d X[3], b[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d x_cam(u(rng), u(rng), 4.0 + 30.0 * (u(rng) + 1));
      X[k] = T.inverse() * x_cam;
      b[k] = x_cam / x_cam.z();  // like K^-1 (u, v, 1)
    }
    std::vector<Pose> sols;
    const int n = solve_p3p(b, X, sols);
    ASSERT_EQ(n, int(sols.size()));
    ASSERT_LE(n, 4);
    double best = 1e9;
    for (const Pose& s : sols) {
      best = std::min(best, (s.R - T.R).norm() + (s.t - T.t).norm());
      // Every solution puts the points on their rays, in front of the camera.
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d x = s * X[k];
        EXPECT_GT(x.z(), 0);
        EXPECT_LT((x.normalized() - b[k].normalized()).norm(), 1e-5);
      }
    }
    found += best < 1e-5;
  }
  // Near-degenerate draws may lose the root to round-off; nearly all must be exact.
  EXPECT_GE(found, trials * 98 / 100) << found << " of " << trials;
}

TEST(P3P, DegenerateSamplesGiveNoSolution) {
  const Eigen::Vector3d b[3] = {{0, 0, 1}, {0.1, 0, 1}, {0, 0.1, 1}};
  const Eigen::Vector3d line[3] = {{0, 0, 5}, {1, 0, 5}, {2, 0, 5}};
  std::vector<Pose> sols;
  EXPECT_EQ(solve_p3p(b, line, sols), 0);
  const Eigen::Vector3d same[3] = {{0, 0, 5}, {0, 0, 5}, {1, 1, 5}};
  EXPECT_EQ(solve_p3p(b, same, sols), 0);
}

}  // namespace
}  // namespace trafficloc
