#pragma once
// A small LO-RANSAC loop, generic over the estimator (in the spirit of PoseLib). An Estimator
// provides:
//   using Model = ...;
//   static constexpr int kSampleSize;
//   std::size_t num_data() const;
//   void minimal_solve(const std::uint32_t* sample, std::vector<Model>& models) const;
//   double score(const Model&, std::size_t& inlier_count) const;  // lower is better (MSAC)
//   void local_optimise(Model&) const;  // e.g. non-minimal fit + refinement on the inliers
// An optional observer sees every scored model (observer(model, score, inlier_count)): it can
// keep more than the single best, e.g. the best model of each heading (pose_hypotheses.hpp).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

namespace trafficloc {

struct RansacOptions {
  int max_iterations = 10000;
  int min_iterations = 0;
  double confidence = 0.999;
  std::uint64_t seed = 0;
  // Data indices from the most to the least trusted (e.g. by match confidence): when given,
  // samples are drawn PROSAC-style, from the best few first, the pool growing to all data by
  // max_iterations. Empty: uniform sampling. Must outlive the call.
  std::span<const std::uint32_t> prosac_order = {};
};

// Uniform sampling: s distinct indices of [0, n).
class UniformSampler {
 public:
  UniformSampler(std::size_t n, std::uint64_t seed) : rng_(seed), pick_(0, n - 1) {}
  template <int s>
  void draw(std::uint32_t (&sample)[s]) {
    for (int k = 0; k < s; ++k) {
      std::uint32_t c;
      do c = static_cast<std::uint32_t>(pick_(rng_));
      while (std::find(sample, sample + k, c) != sample + k);
      sample[k] = c;
    }
  }

 private:
  std::mt19937_64 rng_;
  std::uniform_int_distribution<std::size_t> pick_;
};

// PROSAC (Chum and Matas 2005): sample t draws from the top n(t) of `order`, always including
// the n-th; n grows on the schedule that makes the pool the whole data after `horizon` samples,
// so good matches are tried first and every sample stays possible.
class ProsacSampler {
 public:
  ProsacSampler(std::span<const std::uint32_t> order, int sample_size, int horizon, std::uint64_t seed)
      : order_(order), s_(sample_size), n_(sample_size), rng_(seed) {
    const double N = double(order.size());
    T_n_ = horizon;
    for (int i = 0; i < s_; ++i) T_n_ *= double(s_ - i) / (N - i);
  }
  template <int s>
  void draw(std::uint32_t (&sample)[s]) {
    ++t_;
    if (t_ >= T_n_prime_ && n_ < order_.size()) {
      const double T_next = T_n_ * double(n_ + 1) / double(n_ + 1 - s_);
      T_n_prime_ += std::max(1.0, std::ceil(T_next - T_n_));
      T_n_ = T_next;
      ++n_;
    }
    // While t is inside n's share, the n-th match is in the sample and the rest come from the
    // top n - 1; afterwards all s come from the top n.
    const bool with_newest = t_ <= T_n_prime_ && n_ > std::size_t(s_);
    const std::size_t pool = with_newest ? n_ - 1 : n_;
    std::uniform_int_distribution<std::size_t> pick(0, pool - 1);
    const int from_pool = with_newest ? s - 1 : s;
    for (int k = 0; k < from_pool; ++k) {
      std::uint32_t c;
      do c = order_[pick(rng_)];
      while (std::find(sample, sample + k, c) != sample + k);
      sample[k] = c;
    }
    if (with_newest) sample[s - 1] = order_[n_ - 1];
  }

 private:
  std::span<const std::uint32_t> order_;
  int s_;
  std::size_t n_;
  double T_n_ = 1, T_n_prime_ = 1;
  double t_ = 0;
  std::mt19937_64 rng_;
};

template <typename Model>
struct RansacResult {
  Model model{};
  bool found = false;
  double score = std::numeric_limits<double>::infinity();
  std::size_t inliers = 0;
  int iterations = 0;
};

// Iterations needed to draw one all-inlier sample with probability `confidence`.
inline int ransac_required_iterations(double inlier_ratio, int sample_size, double confidence, int max_iterations) {
  if (inlier_ratio <= 0) return max_iterations;
  const double p_good = std::pow(std::min(inlier_ratio, 1.0), sample_size);
  if (p_good >= 1.0) return 1;
  const double n = std::log(1.0 - confidence) / std::log(1.0 - p_good);
  return static_cast<int>(std::min<double>(max_iterations, std::ceil(std::max(n, 1.0))));
}

struct NoRansacObserver {
  template <typename Model>
  void operator()(const Model&, double, std::size_t) const {}
};

template <typename Estimator, typename Observer = NoRansacObserver>
RansacResult<typename Estimator::Model> ransac(const Estimator& estimator, const RansacOptions& options,
                                               Observer&& observer = {}) {
  using Model = typename Estimator::Model;
  constexpr int s = Estimator::kSampleSize;
  RansacResult<Model> best;
  const std::size_t n = estimator.num_data();
  if (n < std::size_t(s)) return best;
  const bool prosac = !options.prosac_order.empty();
  if (prosac && options.prosac_order.size() != n)
    throw std::invalid_argument("ransac: prosac_order must order all the data");
  UniformSampler uniform(n, options.seed);
  ProsacSampler progressive(options.prosac_order, s, options.max_iterations, options.seed);
  std::vector<Model> models;
  std::uint32_t sample[s];
  int needed = options.max_iterations;
  int it = 0;
  for (; it < std::max(needed, options.min_iterations) && it < options.max_iterations; ++it) {
    if (prosac)
      progressive.draw(sample);
    else
      uniform.draw(sample);
    models.clear();
    estimator.minimal_solve(sample, models);
    for (Model& m : models) {
      std::size_t count = 0;
      const double score = estimator.score(m, count);
      observer(m, score, count);
      if (score >= best.score) continue;
      if (count <= best.inliers) {  // better score, no more support: keep it unpolished
        best = {m, true, score, count, 0};
        continue;
      }
      // More support than ever: polish it on its inliers and keep the polished model if better.
      Model polished = m;
      estimator.local_optimise(polished);
      std::size_t polished_count = 0;
      const double polished_score = estimator.score(polished, polished_count);
      observer(polished, polished_score, polished_count);
      if (polished_score < score) {
        best = {polished, true, polished_score, polished_count, 0};
      } else {
        best = {m, true, score, count, 0};
      }
      needed =
          ransac_required_iterations(double(best.inliers) / double(n), s, options.confidence, options.max_iterations);
    }
  }
  best.iterations = it;
  return best;
}

}  // namespace trafficloc
