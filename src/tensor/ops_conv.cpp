// Image ops on NCHW tensors.
#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/conv.hpp"
#include "trafficloc/tensor/elementwise.hpp"
#include "trafficloc/tensor/flop_count.hpp"
#include "trafficloc/tensor/reduce.hpp"
#include "trafficloc/tensor/shape_ops.hpp"

namespace trafficloc::tensor {

using namespace detail;

namespace {

Kernels::ConvGeom conv_geometry(const Tensor& x, const Tensor& w, int stride, const ConvPadding& padding,
                                bool depthwise, const char* name) {
  check_real(x, name);
  check_real(w, name);
  check_same_backend(x, w, name);
  TL_CHECK(x.dtype() == w.dtype(), name << ": mixed dtypes");
  TL_CHECK(x.rank() == 4, name << ": input must be (N, C, H, W), got " << to_string(x.shape()));
  TL_CHECK(w.rank() == 4, name << ": weight must be rank 4, got " << to_string(w.shape()));
  const int pad = padding.size;
  TL_CHECK(stride >= 1 && pad >= 0 && padding.extra_bottom >= 0 && padding.extra_right >= 0,
           name << ": bad stride " << stride << " / padding " << pad << " (+" << padding.extra_bottom << ", +"
                << padding.extra_right << ")");
  if (depthwise)
    TL_CHECK(w.dim(0) == x.dim(1) && w.dim(1) == 1,
             name << ": weight " << to_string(w.shape()) << " is not (C, 1, kh, kw) for C = " << x.dim(1));
  else
    TL_CHECK(w.dim(1) == x.dim(1), name << ": weight " << to_string(w.shape()) << " does not take "
                                        << x.dim(1) << " input channels");
  Kernels::ConvGeom g{x.dim(0), x.dim(1), x.dim(2), x.dim(3), w.dim(2), w.dim(3), stride, pad, 0, 0};
  // The kernels read zeros outside the input, so the extra rows and columns after it only make
  // the output larger.
  const int64_t padded_h = g.H + 2 * pad + padding.extra_bottom, padded_w = g.W + 2 * pad + padding.extra_right;
  TL_CHECK(padded_h >= g.kh && padded_w >= g.kw && g.kh > 0 && g.kw > 0,
           name << ": kernel " << g.kh << "x" << g.kw << " larger than the padded input");
  g.Ho = (padded_h - g.kh) / stride + 1;
  g.Wo = (padded_w - g.kw) / stride + 1;
  return g;
}

void check_bias(const Tensor& x, const Tensor& bias, int64_t channels, const char* name) {
  if (!bias.defined()) return;
  check_same_backend(x, bias, name);
  TL_CHECK(bias.shape() == Shape{channels}, name << ": bias must have shape (" << channels << ")");
}

// Gradient of a per-channel bias: dy (N, C, H, W) summed over N, H, W.
Tensor bias_grad(const Tensor& gy) {
  return sum(sum(gy.view({gy.dim(0), gy.dim(1), gy.dim(2) * gy.dim(3)}), 2), 0);
}

}  // namespace

Tensor conv2d(const Tensor& x, const Tensor& w, const Tensor& bias, int stride, ConvPadding padding,
              Activation act, float act_scale) {
  if (act != Activation::None && should_record({&x, &w, &bias}))
    return activation_op(conv2d(x, w, bias, stride, padding), act, act_scale);
  Kernels::ConvGeom g = conv_geometry(x, w, stride, padding, false, "conv2d");
  g.act = act;
  g.act_scale = act_scale;
  const int64_t Cout = w.dim(0), K = g.C * g.kh * g.kw, P = g.Ho * g.Wo;
  check_bias(x, bias, Cout, "conv2d");
  Tensor y = empty_like(x, {g.N, Cout, g.Ho, g.Wo}, x.dtype());
  if (y.numel() == 0) return y;
  // A 1x1 convolution with stride 1 and no padding is a GEMM on the input itself: its im2col
  // matrix is x viewed as (N, C, H * W), so neither pass copies it (most of MobileNetV3's convs).
  const bool pointwise = g.kh == 1 && g.kw == 1 && stride == 1 && g.Ho == g.H && g.Wo == g.W && g.pad == 0;
  auto im2col = [x, g, K, P, pointwise] {
    if (pointwise) return x.detach().view({g.N, K, P});
    Tensor cols = empty_like(x, {g.N, K, P}, x.dtype());
    kernels_for(x).im2col(x, cols, g);
    return cols;
  };
  // Vulkan runs an implicit GEMM (no K x P matrix in memory); the CPU expands im2col and runs
  // Eigen's GEMM on it. The backward needs the expanded matrix for dW either way.
  Tensor cols;
  if (kernels_for(x).conv2d_implicit(x, w, bias, y, g)) {
    FlopCount::add(2.0 * double(g.N) * double(Cout) * double(K) * double(P));
  } else {
    cols = im2col();
    GemmDesc d;
    d.M = Cout; d.N = P; d.K = K;
    d.batch = g.N; d.stride_a = 0; d.stride_b = K * P; d.stride_c = Cout * P;
    d.bias = bias.defined() ? BiasMode::PerRow : BiasMode::None;
    d.act = act;
    d.act_scale = act_scale;
    gemm(d, w, cols, y, bias);
  }
  if (should_record({&x, &w, &bias})) {
    record("conv2d", {x, w, bias}, {&y}, [x, w, bias, cols, im2col, g, Cout, K, P, pointwise](const std::vector<Tensor>& gr) {
      const Tensor& gy = gr[0];
      Tensor gx, gw, gb;
      if (x.requires_grad()) {
        if (pointwise) gx = empty_like(x);
        Tensor dcols = pointwise ? gx.view({g.N, K, P}) : empty_like(x, {g.N, K, P}, x.dtype());
        GemmDesc d;  // dcols_n = W^T dY_n
        d.M = K; d.N = P; d.K = Cout; d.trans_a = true;
        d.batch = g.N; d.stride_a = 0; d.stride_b = Cout * P; d.stride_c = K * P;
        gemm(d, w, gy, dcols);
        if (!pointwise) {
          gx = empty_like(x);
          kernels_for(x).col2im(dcols, gx, g);
        }
      }
      if (w.requires_grad()) {
        const Tensor c = cols.defined() ? cols : im2col();
        gw = empty_like(w);
        for (int64_t n = 0; n < g.N; ++n) {  // dW = sum_n dY_n cols_n^T
          GemmDesc d;
          d.M = Cout; d.N = K; d.K = P; d.trans_b = true; d.beta = n ? 1.f : 0.f;
          gemm(d, gy.rows(n, n + 1), c.rows(n, n + 1), gw);
        }
      }
      if (bias.defined() && bias.requires_grad()) gb = bias_grad(gy);
      return std::vector<Tensor>{gx, gw, gb};
    });
  }
  return y;
}

Tensor depthwise_conv2d(const Tensor& x, const Tensor& w, const Tensor& bias, int stride,
                        ConvPadding padding, Activation act, float act_scale) {
  TL_CHECK(act == Activation::None || act == Activation::ReLU || act == Activation::HardSwish,
           "depthwise_conv2d: activation " << to_string(act) << " is not fused (use None, ReLU or HardSwish)");
  if (act != Activation::None && should_record({&x, &w, &bias}))
    return activation_op(depthwise_conv2d(x, w, bias, stride, padding), act, act_scale);
  Kernels::ConvGeom g = conv_geometry(x, w, stride, padding, true, "depthwise_conv2d");
  g.act = act;
  g.act_scale = act_scale;
  check_bias(x, bias, g.C, "depthwise_conv2d");
  Tensor y = empty_like(x, {g.N, g.C, g.Ho, g.Wo}, x.dtype());
  if (y.numel() == 0) return y;
  kernels_for(x).depthwise_conv(x, w, bias, y, g);
  FlopCount::add(2.0 * double(y.numel()) * double(g.kh * g.kw));
  if (should_record({&x, &w, &bias})) {
    record("depthwise_conv2d", {x, w, bias}, {&y}, [x, w, bias, g](const std::vector<Tensor>& gr) {
      Tensor gx = empty_like(x), gw = empty_like(w), gb;
      kernels_for(x).depthwise_conv_backward(x, w, gr[0], gx, gw, g);
      if (bias.defined() && bias.requires_grad()) gb = bias_grad(gr[0]);
      return std::vector<Tensor>{gx, gw, gb};
    });
  }
  return y;
}

Tensor max_pool2x2(const Tensor& x) {
  check_real(x, "max_pool2x2");
  TL_CHECK(x.rank() == 4 && x.dim(2) >= 2 && x.dim(3) >= 2,
           "max_pool2x2: input must be (N, C, H >= 2, W >= 2), got " << to_string(x.shape()));
  const int64_t P = x.dim(0) * x.dim(1), H = x.dim(2), W = x.dim(3);
  Tensor y = empty_like(x, {x.dim(0), x.dim(1), H / 2, W / 2}, x.dtype());
  Tensor idx = empty_like(x, y.shape(), DType::I32);
  if (P) kernels_for(x).max_pool2x2(x, y, idx, P, H, W);
  if (should_record({&x})) {
    record("max_pool2x2", {x}, {&y}, [x, idx, P, H, W](const std::vector<Tensor>& g) {
      Tensor gx = empty_like(x);
      if (P) kernels_for(x).max_pool2x2_backward(g[0], idx, gx, P, H, W);
      return std::vector<Tensor>{gx};
    });
  }
  return y;
}

Tensor global_avg_pool(const Tensor& x) {
  check_real(x, "global_avg_pool");
  TL_CHECK(x.rank() == 4, "global_avg_pool: input must be (N, C, H, W), got " << to_string(x.shape()));
  Tensor flat = x.view({x.dim(0), x.dim(1), x.dim(2) * x.dim(3)});
  if (should_record({&x})) {
    record("reshape", {x}, {&flat}, [s = x.shape()](const std::vector<Tensor>& g) {
      return std::vector<Tensor>{g[0].view(s)};
    });
  }
  return mean(flat, 2);
}

namespace {
Tensor upsample2x(const Tensor& x, bool half_pixel, const char* name) {
  check_real(x, name);
  TL_CHECK(x.rank() == 4, name << ": input must be (N, C, H, W), got " << to_string(x.shape()));
  const int64_t P = x.dim(0) * x.dim(1), H = x.dim(2), W = x.dim(3);
  Tensor y = empty_like(x, {x.dim(0), x.dim(1), 2 * H, 2 * W}, x.dtype());
  if (y.numel()) kernels_for(x).upsample2x(x, y, P, H, W, half_pixel);
  if (should_record({&x})) {
    record(name, {x}, {&y}, [x, P, H, W, half_pixel](const std::vector<Tensor>& g) {
      Tensor gx = empty_like(x);
      if (x.numel()) kernels_for(x).upsample2x_backward(g[0], gx, P, H, W, half_pixel);
      return std::vector<Tensor>{gx};
    });
  }
  return y;
}
}  // namespace

Tensor upsample_bilinear2x(const Tensor& x) { return upsample2x(x, true, "upsample_bilinear2x"); }

Tensor upsample_bilinear2x_asymmetric(const Tensor& x) {
  return upsample2x(x, false, "upsample_bilinear2x_asymmetric");
}

Tensor pad2d(const Tensor& x, int top, int bottom, int left, int right) {
  check_real(x, "pad2d");
  TL_CHECK(x.rank() == 4, "pad2d: input must be (N, C, H, W), got " << to_string(x.shape()));
  TL_CHECK(top >= 0 && bottom >= 0 && left >= 0 && right >= 0,
           "pad2d: padding must be non-negative, got " << top << "/" << bottom << "/" << left << "/" << right);
  const int64_t P = x.dim(0) * x.dim(1), H = x.dim(2), W = x.dim(3);
  const int64_t Ho = H + top + bottom, Wo = W + left + right;
  Tensor y = empty_like(x, {x.dim(0), x.dim(1), Ho, Wo}, x.dtype());
  if (y.numel()) kernels_for(x).pad2d(x, y, P, H, W, Ho, Wo, top, left);
  if (should_record({&x})) {
    record("pad2d", {x}, {&y}, [x, P, H, W, Ho, Wo, top, left](const std::vector<Tensor>& g) {
      Tensor gx = empty_like(x);
      if (x.numel()) kernels_for(x).pad2d(g[0], gx, P, Ho, Wo, H, W, -top, -left);
      return std::vector<Tensor>{gx};
    });
  }
  return y;
}

Tensor concat_channels(const std::vector<Tensor>& xs) {
  TL_CHECK(!xs.empty(), "concat_channels: no inputs");
  TL_CHECK(xs.front().defined() && xs.front().rank() >= 2, "concat_channels: inputs need rank >= 2");
  return concat(xs, 1);
}

}  // namespace trafficloc::tensor
