// matmul and linear through the backend GEMM, forward and backward.
#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/matmul.hpp"
#include "trafficloc/tensor/reduce.hpp"

namespace trafficloc::tensor {

using namespace detail;

namespace {

// op(a) @ op(b) without autograd; a and b are rank 2 (shared) or rank 3 (batched).
Tensor matmul_raw(const Tensor& a, const Tensor& b, bool ta, bool tb) {
  const bool ba = a.rank() == 3, bb = b.rank() == 3;
  const int64_t batch = ba ? a.dim(0) : (bb ? b.dim(0) : 1);
  TL_CHECK(!(ba && bb) || a.dim(0) == b.dim(0),
           "matmul: batch sizes differ: " << a.dim(0) << " and " << b.dim(0));
  const int64_t ar = a.dim(-2), ac = a.dim(-1), br = b.dim(-2), bc = b.dim(-1);
  GemmDesc d;
  d.M = ta ? ac : ar;
  d.K = ta ? ar : ac;
  d.N = tb ? br : bc;
  const int64_t kb = tb ? bc : br;
  TL_CHECK(kb == d.K, "matmul: inner dimensions differ: " << to_string(a.shape())
                      << (ta ? "^T" : "") << " @ " << to_string(b.shape()) << (tb ? "^T" : ""));
  d.trans_a = ta;
  d.trans_b = tb;
  d.batch = batch;
  d.stride_a = ba ? ar * ac : 0;
  d.stride_b = bb ? br * bc : 0;
  d.stride_c = d.M * d.N;
  Shape out = (ba || bb) ? Shape{batch, d.M, d.N} : Shape{d.M, d.N};
  Tensor c = empty_like(a, out, a.dtype());
  if (c.numel() == 0) return c;
  if (d.K == 0) {
    kernels_for(c).fill(c, 0.0);
    return c;
  }
  gemm(d, a, b, c);
  return c;
}

// Gradient of a batched product for an operand that was shared (rank 2): sum over batches.
Tensor sum_batches_if(const Tensor& g, bool shared) { return shared && g.rank() == 3 ? sum(g, 0) : g; }

}  // namespace

Tensor matmul(const Tensor& a, const Tensor& b, bool ta, bool tb) {
  check_real(a, "matmul");
  check_real(b, "matmul");
  check_same_backend(a, b, "matmul");
  TL_CHECK(a.dtype() == b.dtype(), "matmul: mixed dtypes");
  TL_CHECK((a.rank() == 2 || a.rank() == 3) && (b.rank() == 2 || b.rank() == 3),
           "matmul: operands must be rank 2 or 3, got " << to_string(a.shape()) << " and "
                                                         << to_string(b.shape()));
  Tensor c = matmul_raw(a, b, ta, tb);
  if (should_record({&a, &b})) {
    record("matmul", {a, b}, {&c}, [a, b, ta, tb](const std::vector<Tensor>& g) {
      const Tensor& gc = g[0];
      Tensor ga, gb;
      if (a.requires_grad()) {
        ga = ta ? matmul_raw(b, gc, tb, true) : matmul_raw(gc, b, false, !tb);
        ga = sum_batches_if(ga, a.rank() == 2);
      }
      if (b.requires_grad()) {
        gb = tb ? matmul_raw(gc, a, true, ta) : matmul_raw(a, gc, !ta, false);
        gb = sum_batches_if(gb, b.rank() == 2);
      }
      return std::vector<Tensor>{ga, gb};
    });
  }
  return c;
}

Tensor linear(const Tensor& x, const Tensor& w, const Tensor& bias, Activation act) {
  if (act != Activation::None && should_record({&x, &w, &bias})) return activation_op(linear(x, w, bias), act, 1.f);
  check_real(x, "linear");
  check_real(w, "linear");
  check_same_backend(x, w, "linear");
  TL_CHECK(w.rank() == 2 && x.rank() >= 1 && x.dim(-1) == w.dim(1),
           "linear: input " << to_string(x.shape()) << " does not fit weight " << to_string(w.shape()));
  const int64_t in = w.dim(1), outc = w.dim(0), rows = x.numel() / std::max<int64_t>(in, 1);
  if (bias.defined()) {
    check_same_backend(x, bias, "linear");
    TL_CHECK(bias.shape() == Shape{outc}, "linear: bias must have shape (" << outc << ")");
  }
  Shape out_shape = x.shape();
  out_shape.back() = outc;
  Tensor y = empty_like(x, out_shape, x.dtype());
  if (y.numel()) {
    GemmDesc d;
    d.M = rows;
    d.N = outc;
    d.K = in;
    d.trans_b = true;
    d.bias = bias.defined() ? BiasMode::PerColumn : BiasMode::None;
    d.act = act;
    if (in == 0) kernels_for(y).fill(y, 0.0);
    else gemm(d, x, w, y, bias);
  }
  if (should_record({&x, &w, &bias})) {
    record("linear", {x, w, bias}, {&y}, [x, w, bias, rows, in, outc](const std::vector<Tensor>& g) {
      const Tensor gy = g[0].view({rows, outc});
      Tensor gx, gw, gb;
      if (x.requires_grad()) gx = matmul_raw(gy, w, false, false).view(x.shape());
      if (w.requires_grad()) gw = matmul_raw(gy, x.view({rows, in}), true, false);
      if (bias.defined() && bias.requires_grad()) gb = sum(gy, 0);
      return std::vector<Tensor>{gx, gw, gb};
    });
  }
  return y;
}

}  // namespace trafficloc::tensor
