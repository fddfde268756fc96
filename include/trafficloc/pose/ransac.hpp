#pragma once
// A small LO-RANSAC loop, generic over the estimator (in the spirit of PoseLib). An Estimator
// provides:
//   using Model = ...;
//   static constexpr int kSampleSize;
//   std::size_t num_data() const;
//   void minimal_solve(const std::uint32_t* sample, std::vector<Model>& models) const;
//   double score(const Model&, std::size_t& inlier_count) const;  // lower is better (MSAC)
//   void local_optimise(Model&) const;  // e.g. non-minimal fit + refinement on the inliers
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace trafficloc {

struct RansacOptions {
  int max_iterations = 10000;
  int min_iterations = 0;
  double confidence = 0.999;
  std::uint64_t seed = 0;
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
inline int ransac_required_iterations(double inlier_ratio, int sample_size, double confidence,
                                      int max_iterations) {
  if (inlier_ratio <= 0) return max_iterations;
  const double p_good = std::pow(std::min(inlier_ratio, 1.0), sample_size);
  if (p_good >= 1.0) return 1;
  const double n = std::log(1.0 - confidence) / std::log(1.0 - p_good);
  return static_cast<int>(std::min<double>(max_iterations, std::ceil(std::max(n, 1.0))));
}

template <typename Estimator>
RansacResult<typename Estimator::Model> ransac(const Estimator& estimator,
                                               const RansacOptions& options) {
  using Model = typename Estimator::Model;
  constexpr int s = Estimator::kSampleSize;
  RansacResult<Model> best;
  const std::size_t n = estimator.num_data();
  if (n < std::size_t(s)) return best;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::vector<Model> models;
  std::uint32_t sample[s];
  int needed = options.max_iterations;
  int it = 0;
  for (; it < std::max(needed, options.min_iterations) && it < options.max_iterations; ++it) {
    // Draw s distinct indices.
    for (int k = 0; k < s; ++k) {
      std::uint32_t c;
      do c = static_cast<std::uint32_t>(pick(rng));
      while (std::find(sample, sample + k, c) != sample + k);
      sample[k] = c;
    }
    models.clear();
    estimator.minimal_solve(sample, models);
    for (Model& m : models) {
      std::size_t count = 0;
      const double score = estimator.score(m, count);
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
      if (polished_score < score) {
        best = {polished, true, polished_score, polished_count, 0};
      } else {
        best = {m, true, score, count, 0};
      }
      needed = ransac_required_iterations(double(best.inliers) / double(n), s,
                                          options.confidence, options.max_iterations);
    }
  }
  best.iterations = it;
  return best;
}

}  // namespace trafficloc
