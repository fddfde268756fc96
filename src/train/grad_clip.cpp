#include "trafficloc/train/grad_clip.hpp"

#include <cmath>
#include <numeric>

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::train {

using namespace tensor;

namespace {
// Sum of squares of one gradient as a (1) tensor. A reduction kernel runs one thread per output,
// so a large gradient is first folded into up to 256 columns summed in parallel.
Tensor squared_sum(const Tensor& g) {
  const int64_t n = g.numel();
  const Tensor sq = mul(g.view({n}), g.view({n}));
  const int64_t cols = std::gcd(n, int64_t(256));
  if (n > 4096 && cols > 1) return sum(sum(sq.view({n / cols, cols}), 0).view({1, cols}), 1);
  return sum(sq.view({1, n}), 1);
}
}  // namespace

double grad_norm(const std::vector<Tensor>& parameters) {
  NoGradGuard ng;
  std::vector<Tensor> parts;
  for (const Tensor& p : parameters) {
    const Tensor g = p.grad();
    if (g.defined() && g.numel() > 0) parts.push_back(squared_sum(g));
  }
  if (parts.empty()) return 0.0;
  const Tensor all = parts.size() == 1 ? parts.front() : concat(parts, 0);
  const std::vector<float> total = sum(all.view({1, all.numel()}), 1).to_host();
  return std::sqrt(double(total.front()));
}

void scale_gradients(const std::vector<Tensor>& parameters, double factor) {
  NoGradGuard ng;
  for (const Tensor& p : parameters) {
    const Tensor g = p.grad();
    if (g.defined() && p.autograd_meta()) p.autograd_meta()->grad = scale(g, float(factor));
  }
}

ClipResult clip_grad_norm(const std::vector<Tensor>& parameters, double max_norm) {
  TL_CHECK(max_norm > 0, "clip_grad_norm: the limit must be positive, got " << max_norm);
  ClipResult r;
  r.norm = grad_norm(parameters);
  const double factor = max_norm / (r.norm + 1e-6);
  if (!(factor < 1.0)) return r;
  scale_gradients(parameters, factor);
  r.clipped = true;
  return r;
}

}  // namespace trafficloc::train
