// Reductions, softmax and normalisations.
#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/norm.hpp"
#include "trafficloc/tensor/reduce.hpp"
#include "trafficloc/tensor/softmax.hpp"

namespace trafficloc::tensor {

using namespace detail;

namespace {

struct AxisSplit {
  int64_t outer = 1, n = 1, inner = 1;
  Shape reduced;
};

AxisSplit split_axis(const Tensor& x, int axis) {
  const int a = normalize_axis(axis, x.rank());
  AxisSplit s;
  for (int i = 0; i < x.rank(); ++i) {
    if (i < a) s.outer *= x.shape()[i];
    if (i > a) s.inner *= x.shape()[i];
    if (i != a) s.reduced.push_back(x.shape()[i]);
  }
  s.n = x.shape()[a];
  return s;
}

MaxResult reduce_op(ReduceOp op, const Tensor& x, int axis, const char* name) {
  check_real(x, name);
  const AxisSplit s = split_axis(x, axis);
  TL_CHECK(op != ReduceOp::Max || s.n > 0, name << ": empty axis");
  Tensor y = empty_like(x, s.reduced, x.dtype());
  Tensor idx;
  if (op == ReduceOp::Max) idx = empty_like(x, s.reduced, DType::I32);
  if (y.numel()) {
    if (s.n == 0) kernels_for(x).fill(y, 0.0);
    else kernels_for(x).reduce(op, x, s.outer, s.n, s.inner, y, idx);
  }
  if (should_record({&x})) {
    record(name, {x}, {&y}, [x, s, op, idx](const std::vector<Tensor>& g) {
      Tensor gx = empty_like(x);
      if (x.numel()) kernels_for(x).reduce_backward(op, g[0], idx, s.outer, s.n, s.inner, gx);
      return std::vector<Tensor>{gx};
    });
  }
  return {y, idx};
}

MaxResult masked_reduce_op(ReduceOp op, const Tensor& x, const Tensor& mask, int axis,
                           const char* name) {
  check_real(x, name);
  TL_CHECK(mask.defined() && mask.dtype() == DType::I32, name << ": the mask must be an i32 tensor");
  check_same_backend(x, mask, name);
  const AxisSplit s = split_axis(x, axis);
  const int a = normalize_axis(axis, x.rank());
  const Shape lead(x.shape().begin(), x.shape().begin() + a + 1);
  const bool broadcast = mask.shape() != x.shape();
  TL_CHECK(!broadcast || mask.shape() == lead,
           name << ": mask shape " << to_string(mask.shape()) << " is neither " << to_string(x.shape())
                << " nor " << to_string(lead));
  Tensor y = empty_like(x, s.reduced, x.dtype());
  Tensor aux = empty_like(x, s.reduced, DType::I32);
  if (y.numel()) {
    if (s.n == 0) {
      kernels_for(x).fill(y, 0.0);
      kernels_for(x).fill(aux, op == ReduceOp::Max ? -1.0 : 0.0);
    } else {
      kernels_for(x).masked_reduce(op, x, mask, broadcast, s.outer, s.n, s.inner, y, aux);
    }
  }
  if (should_record({&x})) {
    record(name, {x}, {&y}, [x, mask, broadcast, s, op, aux](const std::vector<Tensor>& g) {
      Tensor gx = empty_like(x);
      if (x.numel()) kernels_for(x).masked_reduce_backward(op, g[0], mask, broadcast, aux, s.outer, s.n, s.inner, gx);
      return std::vector<Tensor>{gx};
    });
  }
  return {y, op == ReduceOp::Max ? aux : Tensor()};
}

Tensor softmax_op(bool log, const Tensor& x, const char* name) {
  check_real(x, name);
  TL_CHECK(x.rank() >= 1 && x.dim(-1) > 0, name << ": needs a non-empty last axis");
  const int64_t cols = x.dim(-1), rows = x.numel() / cols;
  Tensor y = empty_like(x);
  if (rows) kernels_for(x).softmax(log, x, y, rows, cols);
  if (should_record({&x})) {
    record(name, {x}, {&y}, [x, y = y.detach(), log, rows, cols](const std::vector<Tensor>& g) {
      Tensor gx = empty_like(x);
      if (rows) kernels_for(x).softmax_backward(log, y, g[0], gx, rows, cols);
      return std::vector<Tensor>{gx};
    });
  }
  return y;
}

}  // namespace

Tensor sum(const Tensor& x, int axis) { return reduce_op(ReduceOp::Sum, x, axis, "sum").values; }
Tensor mean(const Tensor& x, int axis) { return reduce_op(ReduceOp::Mean, x, axis, "mean").values; }
MaxResult max(const Tensor& x, int axis) { return reduce_op(ReduceOp::Max, x, axis, "max"); }

Tensor masked_sum(const Tensor& x, const Tensor& mask, int axis) {
  return masked_reduce_op(ReduceOp::Sum, x, mask, axis, "masked_sum").values;
}
Tensor masked_mean(const Tensor& x, const Tensor& mask, int axis) {
  return masked_reduce_op(ReduceOp::Mean, x, mask, axis, "masked_mean").values;
}
MaxResult masked_max(const Tensor& x, const Tensor& mask, int axis) {
  return masked_reduce_op(ReduceOp::Max, x, mask, axis, "masked_max");
}

Tensor softmax(const Tensor& x) { return softmax_op(false, x, "softmax"); }
Tensor log_softmax(const Tensor& x) { return softmax_op(true, x, "log_softmax"); }

Tensor layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, float eps) {
  check_real(x, "layer_norm");
  TL_CHECK(x.rank() >= 1 && x.dim(-1) > 0, "layer_norm: needs a non-empty last axis");
  const int64_t cols = x.dim(-1), rows = x.numel() / cols;
  TL_CHECK(gamma.defined() && beta.defined() && gamma.shape() == Shape{cols} &&
               beta.shape() == Shape{cols},
           "layer_norm: gamma and beta must have shape (" << cols << ")");
  check_same_backend(x, gamma, "layer_norm");
  check_same_backend(x, beta, "layer_norm");
  TL_CHECK(eps > 0, "layer_norm: eps must be positive");
  Tensor y = empty_like(x);
  Tensor mu = empty_like(x, {rows}, x.dtype());
  Tensor rstd = empty_like(x, {rows}, x.dtype());
  if (rows) kernels_for(x).layer_norm(x, gamma, beta, eps, y, mu, rstd, rows, cols);
  if (should_record({&x, &gamma, &beta})) {
    record("layer_norm", {x, gamma, beta}, {&y},
           [x, gamma, mu, rstd, rows, cols](const std::vector<Tensor>& g) {
             Tensor gx = empty_like(x), gg = empty_like(gamma), gb = empty_like(gamma);
             if (rows) kernels_for(x).layer_norm_backward(x, gamma, mu, rstd, g[0], gx, gg, gb, rows, cols);
             else { kernels_for(x).fill(gg, 0.0); kernels_for(x).fill(gb, 0.0); }
             return std::vector<Tensor>{gx, gg, gb};
           });
  }
  return y;
}

Tensor l2_normalize(const Tensor& x, int axis, float eps) {
  check_real(x, "l2_normalize");
  TL_CHECK(eps > 0, "l2_normalize: eps must be positive");
  const AxisSplit s = split_axis(x, axis);
  Tensor y = empty_like(x);
  Tensor norm = empty_like(x, {s.outer * s.inner}, x.dtype());
  if (x.numel()) kernels_for(x).l2_normalize(x, y, norm, s.outer, s.n, s.inner, eps);
  if (should_record({&x})) {
    record("l2_normalize", {x}, {&y}, [x, y = y.detach(), norm, s](const std::vector<Tensor>& g) {
      Tensor gx = empty_like(x);
      if (x.numel()) kernels_for(x).l2_normalize_backward(y, norm, g[0], gx, s.outer, s.n, s.inner);
      return std::vector<Tensor>{gx};
    });
  }
  return y;
}

}  // namespace trafficloc::tensor
