#include "trafficloc/pose/ransac.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <random>
#include <span>
#include <stdexcept>

namespace trafficloc {
namespace {

// A toy estimator for the generic loop: a 2D line y = a x + b through noisy points.
struct LineEstimator {
  using Model = Eigen::Vector2d;  // (a, b)
  static constexpr int kSampleSize = 2;
  const std::vector<Eigen::Vector2d>& pts;
  double threshold;
  mutable int local_optimisations = 0;

  std::size_t num_data() const { return pts.size(); }
  void minimal_solve(const std::uint32_t* s, std::vector<Model>& models) const {
    const Eigen::Vector2d& p = pts[s[0]];
    const Eigen::Vector2d& q = pts[s[1]];
    if (std::abs(q.x() - p.x()) < 1e-12) return;
    const double a = (q.y() - p.y()) / (q.x() - p.x());
    models.push_back({a, p.y() - a * p.x()});
  }
  double score(const Model& m, std::size_t& inliers) const {
    double total = 0;
    inliers = 0;
    for (const auto& p : pts) {
      const double r = p.y() - (m[0] * p.x() + m[1]);
      const double e2 = std::min(r * r, threshold * threshold);
      inliers += r * r < threshold * threshold;
      total += e2;
    }
    return total;
  }
  void local_optimise(Model& m) const {  // least squares on the inliers
    ++local_optimisations;
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (const auto& p : pts) {
      const double r = p.y() - (m[0] * p.x() + m[1]);
      if (r * r >= threshold * threshold) continue;
      const Eigen::Vector2d row(p.x(), 1.0);
      A += row * row.transpose();
      b += row * p.y();
    }
    if (std::abs(A.determinant()) > 1e-12) m = A.ldlt().solve(b);
  }
};

TEST(Ransac, RequiredIterationsFormula) {
  // log(1 - 0.99) / log(1 - 0.5^3) = 34.5 -> 35.
  EXPECT_EQ(ransac_required_iterations(0.5, 3, 0.99, 100000), 35);
  EXPECT_EQ(ransac_required_iterations(1.0, 3, 0.99, 100000), 1);
  EXPECT_EQ(ransac_required_iterations(0.0, 3, 0.99, 500), 500);
  EXPECT_EQ(ransac_required_iterations(0.01, 3, 0.999, 1000), 1000);  // capped
}

TEST(Ransac, GenericLoopFitsALineWithSeventyPercentOutliers) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-10, 10);
  std::normal_distribution<double> g(0, 0.05);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 1000; ++i) {
    const double x = u(rng);
    pts.push_back(i % 10 < 3 ? Eigen::Vector2d(x, 0.7 * x - 2 + g(rng)) : Eigen::Vector2d(x, u(rng)));
  }
  LineEstimator est{pts, 0.2};
  const auto r = ransac(est, {.max_iterations = 5000, .confidence = 0.999, .seed = 1});
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.model[0], 0.7, 0.01);
  EXPECT_NEAR(r.model[1], -2.0, 0.02);
  EXPECT_GE(r.inliers, 300u);
  EXPECT_LE(r.inliers, 330u);  // the true ones plus a few outliers that happen to lie close
  // Adaptive stopping: far fewer than the cap, at least what the found inlier ratio needs.
  EXPECT_LT(r.iterations, 5000);
  EXPECT_GE(r.iterations, ransac_required_iterations(double(r.inliers) / pts.size(), 2, 0.999, 5000));
  EXPECT_GE(est.local_optimisations, 1);
  // Same seed, same answer.
  const auto again = ransac(est, {.max_iterations = 5000, .confidence = 0.999, .seed = 1});
  EXPECT_EQ(again.model, r.model);
  EXPECT_EQ(again.iterations, r.iterations);
}

TEST(Ransac, ProsacDrawsFromTheBestFirstAndReachesAll) {
  // 200 data ordered by quality (reversed indices, so order != identity).
  std::vector<std::uint32_t> order(200);
  for (std::uint32_t i = 0; i < 200; ++i) order[i] = 199 - i;
  ProsacSampler sampler(order, 3, 2000, 7);
  std::vector<int> rank_of(200);
  for (int r = 0; r < 200; ++r) rank_of[order[r]] = r;
  int worst_rank_first_50 = 0;
  std::vector<bool> seen(200, false);
  for (int t = 0; t < 4000; ++t) {
    std::uint32_t sample[3];
    sampler.draw(sample);
    ASSERT_NE(sample[0], sample[1]);
    ASSERT_NE(sample[0], sample[2]);
    ASSERT_NE(sample[1], sample[2]);
    for (auto c : sample) {
      ASSERT_LT(c, 200u);
      seen[c] = true;
      if (t < 50) worst_rank_first_50 = std::max(worst_rank_first_50, rank_of[c]);
    }
  }
  EXPECT_LT(worst_rank_first_50, 60);                       // early samples come from the top (uniform: ~195 of 200)
  for (int i = 0; i < 200; ++i) EXPECT_TRUE(seen[i]) << i;  // by the horizon, all are drawn
}

TEST(Ransac, ProsacNeedsFarFewerIterationsWhenTheOrderIsInformative) {
  // 3 % inliers overall, but they rank among the first of the order: uniform sampling needs
  // thousands of samples, PROSAC a few.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-10, 10);
  std::normal_distribution<double> g(0, 0.05);
  std::vector<Eigen::Vector2d> pts;
  std::vector<std::uint32_t> good, bad;
  for (std::uint32_t i = 0; i < 1000; ++i) {
    const double x = u(rng);
    const bool inlier = i % 33 == 0;
    pts.push_back(inlier ? Eigen::Vector2d(x, 0.7 * x - 2 + g(rng)) : Eigen::Vector2d(x, u(rng)));
    (inlier ? good : bad).push_back(i);
  }
  std::vector<std::uint32_t> order;
  // An imperfect ranking: the inliers mixed with as many outliers at the top.
  for (std::size_t k = 0; k < good.size(); ++k) {
    order.push_back(good[k]);
    order.push_back(bad[k]);
  }
  for (std::size_t k = good.size(); k < bad.size(); ++k) order.push_back(bad[k]);
  LineEstimator est{pts, 0.2};
  const auto uniform = ransac(est, {.max_iterations = 20000, .confidence = 0.999, .seed = 3});
  const auto prosac = ransac(est, {.max_iterations = 20000, .confidence = 0.999, .seed = 3, .prosac_order = order});
  ASSERT_TRUE(prosac.found);
  EXPECT_NEAR(prosac.model[0], 0.7, 0.02);
  EXPECT_NEAR(prosac.model[1], -2.0, 0.05);
  EXPECT_GE(prosac.inliers, good.size());
  // Both stop on the same rule once the model is found; PROSAC finds it much sooner, which
  // shows as the first iteration with the final support.
  auto first_hit = [&](bool use_prosac) {
    for (int cap = 1; cap <= 20000; cap *= 2) {
      RansacOptions o{.max_iterations = cap, .confidence = 0.999, .seed = 3};
      if (use_prosac) o.prosac_order = order;
      const auto r = ransac(est, o);
      if (r.found && r.inliers >= good.size()) return cap;
    }
    return 1 << 30;
  };
  EXPECT_LE(first_hit(true) * 8, first_hit(false));
  EXPECT_THROW(ransac(est, {.prosac_order = std::span<const std::uint32_t>(order).first(10)}), std::invalid_argument);
  (void)uniform;
}

}  // namespace
}  // namespace trafficloc
