#include "trafficloc/train/losses.hpp"

#include <algorithm>
#include <cmath>

#include "trafficloc/core/error.hpp"

namespace trafficloc::train {

namespace {
double sigmoid(double x) { return x >= 0 ? 1 / (1 + std::exp(-x)) : std::exp(x) / (1 + std::exp(x)); }
// log(1 + exp(x)) without overflow.
double softplus(double x) { return x > 0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x)); }
// BCE(sigmoid(z), y) = softplus(z) - y z.
double bce_logit(double z, int y) { return softplus(z) - y * z; }
}  // namespace

LossGrad balanced_bce_with_logits(const std::vector<double>& z, const std::vector<std::int8_t>& labels) {
  TL_CHECK(z.size() == labels.size(), "bce: " << z.size() << " logits but " << labels.size() << " labels");
  std::size_t count[2] = {0, 0};
  for (std::int8_t l : labels)
    if (l >= 0) ++count[l > 0];
  LossGrad r{0, std::vector<double>(z.size(), 0.0)};
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (labels[i] < 0) continue;
    const int y = labels[i] > 0;
    const double w = 0.5 / double(count[y]);
    r.loss += w * bce_logit(z[i], y);
    r.grad[i] = w * (sigmoid(z[i]) - y);
  }
  return r;
}

LossGrad gal_loss(const std::vector<double>& logits, int heads, const std::vector<std::int8_t>& labels,
                  GalVariant variant) {
  TL_CHECK(heads > 0 && logits.size() == labels.size() * std::size_t(heads),
           "gal: " << logits.size() << " logits do not hold " << heads << " heads of " << labels.size() << " labels");
  const std::size_t n = labels.size();
  std::vector<double> mean(n, 0.0);
  for (int h = 0; h < heads; ++h)
    for (std::size_t i = 0; i < n; ++i) mean[i] += logits[h * n + i] / heads;
  LossGrad per;
  if (variant == GalVariant::bce) {
    per = balanced_bce_with_logits(mean, labels);
  } else {
    std::size_t count[2] = {0, 0};
    for (std::int8_t l : labels)
      if (l >= 0) ++count[l > 0];
    per = {0, std::vector<double>(n, 0.0)};
    for (std::size_t i = 0; i < n; ++i) {
      if (labels[i] < 0) continue;
      const int y = labels[i] > 0;
      const double w = 0.5 / double(count[y]), s = sigmoid(mean[i]);
      per.loss += w * std::abs(s - y);
      per.grad[i] = w * (s > y ? 1.0 : -1.0) * s * (1 - s);
    }
  }
  LossGrad r{per.loss, std::vector<double>(logits.size())};
  for (int h = 0; h < heads; ++h)
    for (std::size_t i = 0; i < n; ++i) r.grad[h * n + i] = per.grad[i] / heads;
  return r;
}

namespace {
// Pairwise cosine distances d = 1 - f_a.f_b of unit vectors, in [0, 2] (the authors' code; the
// Euclidean distance sqrt(2 - 2 cos) would make the margins far stricter and its gradient 1 / d
// explode for near-duplicates). Items 0..k-1 are points, k..2k-1 patches.
Eigen::MatrixXd pair_distances(const std::vector<double>& points, const std::vector<double>& patches, int channels) {
  const int k = int(points.size() / std::size_t(channels)), n = 2 * k;
  auto feature = [&](int i) { return i < k ? &points[std::size_t(i) * channels] : &patches[std::size_t(i - k) * channels]; };
  Eigen::MatrixXd d(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      double s = 0;
      for (int c = 0; c < channels; ++c) s += feature(a)[c] * feature(b)[c];
      d(a, b) = d(b, a) = 1 - s;
    }
  return d;
}
}  // namespace

Eigen::MatrixXd circle_weights(const std::vector<double>& points, const std::vector<double>& patches, int channels,
                               const ContrastiveOptions& o) {
  const Eigen::MatrixXd d = pair_distances(points, patches, channels);
  const int n = int(d.rows()), k = n / 2;
  Eigen::MatrixXd w(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const bool positive = b == (a < k ? a + k : a - k);
      w(a, b) = positive ? o.gamma * std::max(0.0, d(a, b) - o.positive_margin)
                         : o.gamma * std::max(0.0, o.negative_margin - d(a, b));
    }
  return w;
}

LossGrad contrastive_loss(const std::vector<double>& points, const std::vector<double>& patches, int channels,
                          const std::vector<Eigen::Vector2d>& positions, const ContrastiveOptions& o) {
  TL_CHECK(channels > 0 && points.size() == positions.size() * channels && patches.size() == points.size(),
           "contrastive loss: features do not match " << positions.size() << " pairs of " << channels << " channels");
  // The weights are held constant, as in the circle loss: they only say how far a pair is from its optimum.
  return contrastive_loss_with_weights(points, patches, channels, positions, o, circle_weights(points, patches, channels, o));
}

LossGrad contrastive_loss_with_weights(const std::vector<double>& points, const std::vector<double>& patches, int channels,
                                       const std::vector<Eigen::Vector2d>& positions, const ContrastiveOptions& o,
                                       const Eigen::MatrixXd& w) {
  const int k = int(positions.size());
  TL_CHECK(channels > 0 && points.size() == std::size_t(k) * channels && patches.size() == points.size(),
           "contrastive loss: features do not match " << k << " pairs of " << channels << " channels");
  const int n = 2 * k;
  TL_CHECK(w.rows() == n && w.cols() == n, "contrastive loss: weights of the wrong size");
  auto feature = [&](int i) { return i < k ? &points[std::size_t(i) * channels] : &patches[std::size_t(i - k) * channels]; };
  const Eigen::MatrixXd d = pair_distances(points, patches, channels);
  Eigen::MatrixXd dl_dd = Eigen::MatrixXd::Zero(n, n);
  int anchors = 0;
  double total = 0;
  std::vector<int> neg;
  for (int a = 0; a < n; ++a) {
    const int partner = a < k ? a + k : a - k;
    neg.clear();
    for (int b = 0; b < n; ++b) {
      if (b == a || b == partner) continue;
      if (!o.intra && (a < k) == (b < k)) continue;
      if ((positions[a % k] - positions[b % k]).norm() > o.safe_radius) neg.push_back(b);
    }
    if (neg.empty()) continue;
    ++anchors;
    const double lp = w(a, partner) * (d(a, partner) - o.positive_margin);  // one positive: its term is the logsumexp
    double mx = -1e300;
    std::vector<double> t(neg.size());
    for (std::size_t j = 0; j < neg.size(); ++j) {
      t[j] = w(a, neg[j]) * (o.negative_margin - d(a, neg[j]));
      mx = std::max(mx, t[j]);
    }
    double se = 0;
    for (double v : t) se += std::exp(v - mx);
    const double ln = mx + std::log(se);
    total += softplus(lp + ln);
    const double outer = sigmoid(lp + ln);
    dl_dd(a, partner) += outer * w(a, partner);
    for (std::size_t j = 0; j < neg.size(); ++j) dl_dd(a, neg[j]) -= outer * std::exp(t[j] - ln) * w(a, neg[j]);
  }
  LossGrad r{0, std::vector<double>(2 * points.size(), 0.0)};
  if (anchors == 0) return r;
  // Divided by gamma, as the authors do: softplus of gamma-scaled terms grows like gamma, and
  // undivided this one loss would weigh about gamma times every other term.
  const double scale = 1.0 / (anchors * o.gamma);
  r.loss = total * scale;
  // d = 1 - s: dd/ds = -1; s_ab = f_a . f_b.
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      if (dl_dd(a, b) == 0) continue;
      const double g = -dl_dd(a, b) * scale;
      double* ga = &r.grad[std::size_t(a) * channels];
      double* gb = &r.grad[std::size_t(b) * channels];
      for (int c = 0; c < channels; ++c) {
        ga[c] += g * feature(b)[c];
        gb[c] += g * feature(a)[c];
      }
    }
  return r;
}

LossGrad mean_l2_distance(const std::vector<double>& p, const std::vector<Eigen::Vector2d>& target) {
  TL_CHECK(p.size() == 2 * target.size(), "l2 loss: " << p.size() / 2 << " predictions but " << target.size() << " targets");
  LossGrad r{0, std::vector<double>(p.size(), 0.0)};
  const double n = double(std::max<std::size_t>(target.size(), 1));
  for (std::size_t i = 0; i < target.size(); ++i) {
    const Eigen::Vector2d e(p[2 * i] - target[i].x(), p[2 * i + 1] - target[i].y());
    const double len = std::sqrt(e.squaredNorm() + 1e-12);
    r.loss += len / n;
    r.grad[2 * i] = e.x() / len / n;
    r.grad[2 * i + 1] = e.y() / len / n;
  }
  return r;
}

LossGrad cross_entropy(const std::vector<double>& logits, int cells, const std::vector<int>& target) {
  TL_CHECK(cells > 0 && logits.size() == target.size() * std::size_t(cells), "cross entropy: shape mismatch");
  LossGrad r{0, std::vector<double>(logits.size(), 0.0)};
  const double n = double(std::max<std::size_t>(target.size(), 1));
  for (std::size_t i = 0; i < target.size(); ++i) {
    TL_CHECK(target[i] >= 0 && target[i] < cells, "cross entropy: target " << target[i] << " outside " << cells << " cells");
    const double* z = &logits[i * cells];
    const double mx = *std::max_element(z, z + cells);
    double se = 0;
    for (int c = 0; c < cells; ++c) se += std::exp(z[c] - mx);
    const double lse = mx + std::log(se);
    r.loss += (lse - z[target[i]]) / n;
    for (int c = 0; c < cells; ++c) r.grad[i * cells + c] = (std::exp(z[c] - lse) - (c == target[i])) / n;
  }
  return r;
}

}  // namespace trafficloc::train
