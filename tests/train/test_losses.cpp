// The host losses: fp64 central finite differences of every analytic gradient, and a
// hand-computed tiny case each.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/train/losses.hpp"

namespace trafficloc::train {
namespace {

// Checks grad against central differences of loss(x) at every coordinate.
void expect_gradient(const std::function<LossGrad(const std::vector<double>&)>& f, std::vector<double> x,
                     double tol = 1e-6) {
  const LossGrad at = f(x);
  ASSERT_EQ(at.grad.size(), x.size());
  const double h = 1e-6;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double keep = x[i];
    x[i] = keep + h;
    const double up = f(x).loss;
    x[i] = keep - h;
    const double down = f(x).loss;
    x[i] = keep;
    EXPECT_NEAR(at.grad[i], (up - down) / (2 * h), tol * std::max(1.0, std::abs(at.grad[i]))) << "coordinate " << i;
  }
}

std::vector<double> random_values(std::size_t n, std::uint32_t seed, double scale = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> d(0, scale);
  std::vector<double> v(n);
  for (double& x : v) x = d(rng);
  return v;
}

std::vector<double> unit_rows(std::vector<double> v, int channels) {
  for (std::size_t r = 0; r < v.size() / channels; ++r) {
    double n = 0;
    for (int c = 0; c < channels; ++c) n += v[r * channels + c] * v[r * channels + c];
    for (int c = 0; c < channels; ++c) v[r * channels + c] /= std::sqrt(n);
  }
  return v;
}

TEST(Losses, BalancedBceHandCase) {
  // One positive at logit 0 and two negatives at logit 0 and ln 3: 0.5 ln 2 + 0.5 (ln 2 + ln 4) / 2.
  const LossGrad r = balanced_bce_with_logits({0.0, 0.0, std::log(3.0), 5.0}, {1, 0, 0, -1});
  EXPECT_NEAR(r.loss, 0.5 * std::log(2.0) + 0.25 * (std::log(2.0) + std::log(4.0)), 1e-12);
  EXPECT_NEAR(r.grad[0], 0.5 * (0.5 - 1), 1e-12);
  EXPECT_NEAR(r.grad[2], 0.25 * 0.75, 1e-12);
  EXPECT_EQ(r.grad[3], 0.0);  // ignored
  const std::vector<std::int8_t> labels{1, 0, -1, 0, 1, 1};
  expect_gradient([&](const std::vector<double>& z) { return balanced_bce_with_logits(z, labels); }, random_values(6, 1));
  EXPECT_THROW(balanced_bce_with_logits({0.0}, {1, 0}), Error);
}

TEST(Losses, GalMeansHeadsBothVariants) {
  // Two heads averaging to logit 0 on a positive: BCE ln 2, each head's gradient (0.5 - 1) / 2.
  const LossGrad r = gal_loss({1.0, -1.0}, 2, {1});
  EXPECT_NEAR(r.loss, 0.5 * std::log(2.0), 1e-12);
  EXPECT_NEAR(r.grad[0], 0.5 * -0.5 / 2, 1e-12);
  const std::vector<std::int8_t> labels{1, 0, -1, 0, 1, 0};
  for (GalVariant v : {GalVariant::bce, GalVariant::l1})
    expect_gradient([&](const std::vector<double>& z) { return gal_loss(z, 3, labels, v); }, random_values(18, 2));
  const LossGrad l1 = gal_loss({0.0}, 1, {0}, GalVariant::l1);  // |sigmoid(0) - 0| weighted 0.5
  EXPECT_NEAR(l1.loss, 0.25, 1e-12);
  EXPECT_THROW(gal_loss({0.0, 1.0, 2.0}, 2, {1}), Error);
}

TEST(Losses, ContrastiveIclAndNcl) {
  const int k = 4, c = 3;
  const std::vector<Eigen::Vector2d> pos{{0, 0}, {3, 0}, {0, 3}, {3, 3}};
  const std::vector<double> p = unit_rows(random_values(k * c, 3), c), i = unit_rows(random_values(k * c, 4), c);
  for (bool intra : {true, false}) {
    ContrastiveOptions o;
    o.intra = intra;
    // The circle loss holds its pair weights constant: differentiate with them fixed.
    const Eigen::MatrixXd w = circle_weights(p, i, c, o);
    auto f = [&](const std::vector<double>& x) {
      const std::vector<double> a(x.begin(), x.begin() + k * c), b(x.begin() + k * c, x.end());
      return contrastive_loss_with_weights(a, b, c, pos, o, w);
    };
    EXPECT_EQ(contrastive_loss(p, i, c, pos, o).grad, f([&] { auto x = p; x.insert(x.end(), i.begin(), i.end()); return x; }()).grad);
    std::vector<double> x = p;
    x.insert(x.end(), i.begin(), i.end());
    expect_gradient(f, x, 1e-5);
  }
  // Hand case: one pair perfectly matched (d_p = 0 < m_p: no positive weight) and its only
  // negative at d_n = 1 - cos = 2 > m_n: both terms vanish, loss = log(1 + e^0 e^0) / gamma = ln 2 / 10
  // per anchor.
  ContrastiveOptions o;
  o.intra = false;
  const LossGrad r = contrastive_loss({1, 0, -1, 0}, {1, 0, -1, 0}, 2, {{0, 0}, {5, 0}}, o);
  EXPECT_NEAR(r.loss, std::log(2.0) / 10, 1e-9);
  // ICL adds the intra-modal negative (distance 2 again): two zero terms, log(1 + 2) / gamma per anchor.
  o.intra = true;
  EXPECT_NEAR(contrastive_loss({1, 0, -1, 0}, {1, 0, -1, 0}, 2, {{0, 0}, {5, 0}}, o).loss, std::log(3.0) / 10, 1e-9);
  // Pairs inside the safe radius are not negatives: no anchor has a negative, the loss is 0.
  EXPECT_EQ(contrastive_loss({1, 0, -1, 0}, {1, 0, -1, 0}, 2, {{0, 0}, {0.5, 0}}, o).loss, 0.0);
}

// The margins are on the cosine distance d = 1 - cos: a positive at cos 0.85 (d = 0.15 < m_p = 0.2)
// and a negative at cos -0.85 (d = 1.85 > m_n = 1.8) both get zero weight, so every anchor costs
// exactly ln 2 / gamma and nothing moves. (With d = |f_a - f_b| = sqrt(2 - 2 cos) the positive sits
// at d = 0.55 and would be pulled.)
TEST(Losses, ContrastiveMarginsAreOnTheCosineDistance) {
  const double c = 0.85, s = std::sqrt(1 - c * c);
  ContrastiveOptions o;
  o.intra = false;
  // p0 = (1, 0, 0), p1 = -p0; i0 = (c, s, 0), i1 = (-c, 0, s): both positives at cos c = 0.85,
  // both cross pairs (p0.i1, p1.i0) at cos -0.85.
  const std::vector<double> points{1, 0, 0, -1, 0, 0};
  const std::vector<double> patches{c, s, 0, -c, 0, s};
  const LossGrad r = contrastive_loss(points, patches, 3, {{0, 0}, {5, 0}}, o);
  EXPECT_NEAR(r.loss, std::log(2.0) / o.gamma, 1e-12);
  for (double g : r.grad) EXPECT_EQ(g, 0.0);
  const Eigen::MatrixXd w = circle_weights(points, patches, 3, o);
  EXPECT_EQ(w(0, 2), 0.0);  // positive p0 - i0
  EXPECT_EQ(w(0, 3), 0.0);  // negative p0 - i1
}

// The loss is the authors' softplus(lse_pos + lse_neg) divided by gamma: a hand-computed case with
// non-zero weights. Pair 0 at cos 0.5 (d_p = 0.5: a_p = 10 * 0.3, term a_p (d_p - m_p) = 0.9),
// pair 1 identical (d_p = 0), every cross pair orthogonal (d_n = 1: a_n = 10 * 0.8, term 6.4).
TEST(Losses, ContrastiveScaleIsDividedByGamma) {
  ContrastiveOptions o;
  o.intra = false;
  const double h = std::sqrt(0.75);
  const std::vector<double> points{1, 0, 0, 0, 0, 1};
  const std::vector<double> patches{0.5, h, 0, 0, 0, 1};
  const LossGrad r = contrastive_loss(points, patches, 3, {{0, 0}, {5, 0}}, o);
  auto softplus = [](double x) { return std::log1p(std::exp(x)); };
  // Anchors p0 and i0: 0.9 + 6.4; anchors p1 and i1: 0 + 6.4.
  EXPECT_NEAR(r.loss, (2 * softplus(7.3) + 2 * softplus(6.4)) / 4 / 10, 1e-9);
  const Eigen::MatrixXd w = circle_weights(points, patches, 3, o);
  EXPECT_NEAR(w(0, 2), 10 * 0.3, 1e-12);
  EXPECT_NEAR(w(0, 3), 10 * 0.8, 1e-12);
  EXPECT_EQ(w(1, 3), 0.0);
  // A near-duplicate negative (cos 1 - 1e-9) has a finite gradient (d = 1 - cos has no 1 / d).
  const LossGrad dup = contrastive_loss({1, 0, 1, 1e-9}, {0, 1, 0, -1}, 2, {{0, 0}, {5, 0}}, {});
  for (double g : dup.grad) EXPECT_TRUE(std::isfinite(g) && std::abs(g) < 10);
}

TEST(Losses, MeanL2AndCrossEntropy) {
  const LossGrad d = mean_l2_distance({3, 4, 0, 0}, {{0, 0}, {0, 0}});
  EXPECT_NEAR(d.loss, 2.5, 1e-6);  // |e| is sqrt(e^2 + 1e-12)
  EXPECT_NEAR(d.grad[0], 0.6 / 2, 1e-6);
  expect_gradient([](const std::vector<double>& x) { return mean_l2_distance(x, {{0.5, 1}, {-2, 3}}); }, {1, 2, 3, 4});
  const LossGrad ce = cross_entropy({0, 0, 0, 0}, 4, {2});
  EXPECT_NEAR(ce.loss, std::log(4.0), 1e-12);
  EXPECT_NEAR(ce.grad[2], 0.25 - 1, 1e-12);
  expect_gradient([](const std::vector<double>& x) { return cross_entropy(x, 3, {0, 2}); }, random_values(6, 5));
  EXPECT_THROW(cross_entropy({0, 0}, 2, {2}), Error);
}

}  // namespace
}  // namespace trafficloc::train
