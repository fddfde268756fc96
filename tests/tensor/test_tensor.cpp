// Tensor storage, views and the autograd tape on the CPU backend.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::tensor {
namespace {

TEST(Tensor, UploadDownloadAndViews) {
  cpu::CpuBackend be(1);
  const std::vector<float> v{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  Tensor t = Tensor::from_host(be, {3, 4}, std::span<const float>(v));
  EXPECT_EQ(t.numel(), 12);
  EXPECT_EQ(t.dim(-1), 4);
  EXPECT_EQ(t.to_host(), v);
  Tensor r = t.rows(1, 3);
  EXPECT_EQ(r.shape(), (Shape{2, 4}));
  EXPECT_EQ(r.buffer(), t.buffer());  // no copy
  EXPECT_EQ(r.to_host(), std::vector<float>(v.begin() + 4, v.end()));
  Tensor w = t.view({2, -1});
  EXPECT_EQ(w.shape(), (Shape{2, 6}));
  EXPECT_THROW(t.view({5, -1}), Error);
  EXPECT_THROW(t.rows(2, 4), Error);
  EXPECT_THROW(Tensor::from_host(be, {2, 2}, std::span<const float>(v)), Error);
  Tensor z = Tensor::zeros(be, {2, 3});
  EXPECT_EQ(z.to_host(), std::vector<float>(6, 0.f));
  Tensor d = t.to(be, DType::F64);
  EXPECT_EQ(d.dtype(), DType::F64);
  EXPECT_DOUBLE_EQ(d.to_host_f64()[7], 7.0);
}

TEST(Tensor, ArenaReusesFreedBuffersOfTheSameSizeClass) {
  cpu::CpuBackend be(1);
  Arena arena(be);
  const Buffer* first = nullptr;
  {
    Tensor a = Tensor::zeros(be, {100, 7});
    first = a.buffer().get();
  }
  EXPECT_GT(arena.cached_bytes(), 0u);
  Tensor b = Tensor::zeros(be, {99, 7});  // same size class
  EXPECT_EQ(b.buffer().get(), first);
  Tensor c = Tensor::zeros(be, {100, 7});  // the first is taken: a new one
  EXPECT_NE(c.buffer().get(), first);
  EXPECT_EQ(arena.allocations(), 3u);
  EXPECT_EQ(arena.reuses(), 1u);
  EXPECT_EQ(b.to_host(), std::vector<float>(99 * 7, 0.f));
}

TEST(Tensor, BadShapesAreReported) {
  cpu::CpuBackend be(1);
  Tensor a = Tensor::zeros(be, {3, 4}), b = Tensor::zeros(be, {3});
  EXPECT_THROW(add(a, b), Error);
  EXPECT_THROW(matmul(a, a), Error);
  EXPECT_THROW(attention(a.view({1, 3, 4}), a.view({1, 3, 4}), a.view({1, 3, 4}), 3), Error);
  const std::vector<int32_t> idx{0, 5};
  EXPECT_THROW(gather_rows(a, idx), Error);
  EXPECT_THROW(layer_norm(a, b, b), Error);
  EXPECT_THROW(conv2d(a.view({1, 1, 3, 4}), Tensor::zeros(be, {1, 2, 3, 3}), Tensor()), Error);
}

TEST(Autograd, AccumulatesLeafGradientsAndClearsTape) {
  cpu::CpuBackend be(1);
  const std::vector<double> xv{1.0, -2.0, 3.0};
  Tensor x = Tensor::from_host(be, {3}, std::span<const double>(xv));
  x.requires_grad_();
  // y = sum(x * x + 3x): dy/dx = 2x + 3
  Tensor y = sum(add(mul(x, x), scale(x, 3.f)), 0);
  EXPECT_GT(tape_size(), 0u);
  backward(y);
  EXPECT_EQ(tape_size(), 0u);
  std::vector<double> g = x.grad().to_host_f64();
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(g[i], 2 * xv[i] + 3);
  // A second pass accumulates into the leaf.
  backward(sum(x, 0));
  g = x.grad().to_host_f64();
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(g[i], 2 * xv[i] + 4);
  x.zero_grad();
  EXPECT_FALSE(x.grad().defined());
}

TEST(Tensor, CastConvertsAndItsGradientConvertsBack) {
  cpu::CpuBackend be(1);
  const std::vector<float> xv{1.5f, -2.25f, 0.1f, 4.f};
  Tensor x = Tensor::from_host(be, {4}, std::span<const float>(xv));
  EXPECT_EQ(cast(x, DType::F32).buffer(), x.buffer()) << "same dtype: x itself";
  x.requires_grad_();
  const Tensor wide = cast(slice_rows(x, 1, 4), DType::F64);  // an offset view
  EXPECT_EQ(wide.dtype(), DType::F64);
  const std::vector<double> w = wide.to_host_f64();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(w[std::size_t(i)], double(xv[std::size_t(i) + 1]));
  // y = sum(cast(x)^2) over the view: dy/dx = 2x there, 0 at the first element, in x's dtype.
  backward(sum(mul(wide, wide), 0));
  EXPECT_EQ(x.grad().dtype(), DType::F32);
  const std::vector<float> g = x.grad().to_host();
  EXPECT_EQ(g[0], 0.f);
  for (int i = 1; i < 4; ++i) EXPECT_FLOAT_EQ(g[std::size_t(i)], 2 * xv[std::size_t(i)]);
  EXPECT_THROW(cast(x, DType::I32), Error);
}

TEST(Autograd, NoGradRecordsNothing) {
  cpu::CpuBackend be(1);
  Tensor x = Tensor::full(be, {4, 4}, 0.5);
  x.requires_grad_();
  {
    NoGradGuard ng;
    Tensor y = relu(matmul(x, x));
    EXPECT_FALSE(y.requires_grad());
    EXPECT_EQ(tape_size(), 0u);
  }
  Tensor y = relu(x);
  EXPECT_TRUE(y.requires_grad());
  EXPECT_EQ(tape_size(), 1u);
  clear_tape();
  EXPECT_EQ(tape_size(), 0u);
  EXPECT_THROW(backward(Tensor::zeros(be, {1})), Error);
}

TEST(Autograd, HostLossGradientInjectedIntoTheGraph) {
  // Loss computed on the host with Eigen: L = 0.5 |softmax(W x) - t|^2, seeded back into
  // backward(); compare dL/dW with a host-only finite difference.
  cpu::CpuBackend be(1);
  const std::vector<double> wv{0.3, -0.2, 0.5, 0.1, 0.7, -0.4};
  const std::vector<double> xv{1.0, -0.5};
  const Eigen::Vector3d target(0.2, 0.5, 0.3);
  auto host_loss = [&](const std::vector<double>& w, Eigen::Vector3d* grad_p) {
    cpu::CpuBackend b2(1);
    NoGradGuard ng;
    Tensor W = Tensor::from_host(b2, {3, 2}, std::span<const double>(w));
    Tensor X = Tensor::from_host(b2, {1, 2}, std::span<const double>(xv));
    std::vector<double> p = softmax(linear(X, W)).to_host_f64();
    Eigen::Vector3d pv(p[0], p[1], p[2]);
    if (grad_p) *grad_p = pv - target;
    return 0.5 * (pv - target).squaredNorm();
  };
  Tensor W = Tensor::from_host(be, {3, 2}, std::span<const double>(wv));
  W.requires_grad_();
  Tensor X = Tensor::from_host(be, {1, 2}, std::span<const double>(xv));
  Tensor p = softmax(linear(X, W));
  // The host part: download, loss and gradient with Eigen, upload the gradient.
  std::vector<double> ph = p.to_host_f64();
  Eigen::Vector3d pv(ph[0], ph[1], ph[2]);
  Eigen::Vector3d dp = pv - target;
  const std::vector<double> dpv{dp[0], dp[1], dp[2]};
  backward({{p, Tensor::from_host(be, {1, 3}, std::span<const double>(dpv))}});
  const std::vector<double> g = W.grad().to_host_f64();
  for (int i = 0; i < 6; ++i) {
    std::vector<double> wp = wv, wm = wv;
    wp[i] += 1e-6;
    wm[i] -= 1e-6;
    const double numeric = (host_loss(wp, nullptr) - host_loss(wm, nullptr)) / 2e-6;
    EXPECT_NEAR(g[i], numeric, 1e-8);
  }
}

TEST(Ops, AsymmetricUpsampleSamplesAtHalfTheOutputIndex) {
  // TF's legacy ResizeBilinear x2: out[o] = lerp at o / 2, the last column clamped.
  cpu::CpuBackend be(1);
  const std::vector<float> v{1, 3, 7, 2, 4, 8};
  Tensor x = Tensor::from_host(be, {1, 1, 2, 3}, std::span<const float>(v));
  const std::vector<float> y = upsample_bilinear2x_asymmetric(x).to_host();
  const std::vector<float> row0{1, 2, 3, 5, 7, 7}, row2{2, 3, 4, 6, 8, 8};
  ASSERT_EQ(y.size(), 24u);
  for (int j = 0; j < 6; ++j) {
    EXPECT_FLOAT_EQ(y[j], row0[j]);
    EXPECT_FLOAT_EQ(y[6 + j], 0.5f * (row0[j] + row2[j]));
    EXPECT_FLOAT_EQ(y[12 + j], row2[j]);
    EXPECT_FLOAT_EQ(y[18 + j], row2[j]);
  }
}

TEST(Ops, Pad2dPlacesTheInputAndZerosTheBorder) {
  cpu::CpuBackend be(1);
  const std::vector<float> v{1, 2, 3, 4};
  Tensor x = Tensor::from_host(be, {1, 1, 2, 2}, std::span<const float>(v));
  Tensor y = pad2d(x, 1, 0, 0, 2);
  ASSERT_EQ(y.shape(), (Shape{1, 1, 3, 4}));
  const std::vector<float> want{0, 0, 0, 0, 1, 2, 0, 0, 3, 4, 0, 0};
  EXPECT_EQ(y.to_host(), want);
  EXPECT_THROW(pad2d(x, -1, 0, 0, 0), Error);
}

// 2 flops per multiply-add of GEMMs, convolutions and attention; an inner count adds to the outer.
TEST(Ops, FlopCountCountsMultiplyAddsAndNests) {
  cpu::CpuBackend be(1);
  NoGradGuard ng;
  const Tensor a = Tensor::full(be, {3, 4}, 0.5), b = Tensor::full(be, {4, 5}, 0.25);
  const Tensor x = Tensor::full(be, {1, 2, 6, 5}, 1.0), w = Tensor::full(be, {3, 2, 3, 3}, 0.1);
  const Tensor dw = Tensor::full(be, {2, 1, 3, 3}, 0.1);
  const Tensor q = Tensor::full(be, {1, 7, 8}, 0.1), k = Tensor::full(be, {1, 9, 8}, 0.2);
  FlopCount outer;
  matmul(a, b);
  EXPECT_EQ(outer.flops(), 2.0 * 3 * 5 * 4);
  {
    FlopCount inner;
    conv2d(x, w, Tensor(), 1, 1);  // 3 x (2*3*3) x (6*5)
    EXPECT_EQ(inner.flops(), 2.0 * 3 * 18 * 30);
  }
  EXPECT_EQ(outer.flops(), 2.0 * 3 * 5 * 4 + 2.0 * 3 * 18 * 30);
  FlopCount depthwise;
  depthwise_conv2d(x, dw, Tensor(), 1, 1);  // 2 x 6 x 5 outputs, 9 taps
  EXPECT_EQ(depthwise.flops(), 2.0 * 60 * 9);
  FlopCount att;
  attention(q, k, k, 2);  // q.k and p.v: 2 heads x 7 x 9 x 4, twice
  EXPECT_EQ(att.flops(), 4.0 * 2 * 7 * 9 * 4);
}

// Extra padding after the input equals convolving an explicitly padded copy (TF 'SAME').
TEST(Ops, ConvExtraPaddingEqualsAPaddedCopy) {
  cpu::CpuBackend be(1);
  auto values = [](int64_t n, double step) {
    std::vector<float> v(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = float(std::sin(step * double(i + 1)));
    return v;
  };
  const Tensor x = Tensor::from_host(be, {1, 3, 8, 6}, std::span<const float>(values(144, 0.7)));
  const Tensor w = Tensor::from_host(be, {2, 3, 3, 3}, std::span<const float>(values(54, 1.3)));
  const Tensor dw = Tensor::from_host(be, {3, 1, 5, 5}, std::span<const float>(values(75, 0.4)));
  const Tensor conv = conv2d(x, w, Tensor(), 2, ConvPadding(0, 1, 1));
  ASSERT_EQ(conv.shape(), (Shape{1, 2, 4, 3}));
  EXPECT_EQ(conv.to_host(), conv2d(pad2d(x, 0, 1, 0, 1), w, Tensor(), 2, 0).to_host());
  const Tensor depthwise = depthwise_conv2d(x, dw, Tensor(), 2, ConvPadding(1, 1, 2));
  ASSERT_EQ(depthwise.shape(), (Shape{1, 3, 4, 3}));
  EXPECT_EQ(depthwise.to_host(), depthwise_conv2d(pad2d(x, 0, 1, 0, 2), dw, Tensor(), 2, 1).to_host());
  EXPECT_THROW(conv2d(x, w, Tensor(), 1, ConvPadding(0, -1, 0)), Error);
}

TEST(Ops, AttentionLogitsAreUnscaledDotProducts) {
  cpu::CpuBackend be(1);
  std::vector<double> q(1 * 2 * 4), k(1 * 3 * 4);
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = 0.1 * double(i) - 0.3;
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = 0.05 * double(i * i % 7) - 0.2;
  Tensor Q = Tensor::from_host(be, {1, 2, 4}, std::span<const double>(q));
  Tensor K = Tensor::from_host(be, {1, 3, 4}, std::span<const double>(k));
  AttentionResult r = attention(Q, K, K, 2, {1});
  ASSERT_EQ(r.logits.shape(), (Shape{1, 1, 2, 3}));
  const std::vector<double> l = r.logits.to_host_f64();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) {
      double dot = 0;
      for (int d = 0; d < 2; ++d) dot += q[i * 4 + 2 + d] * k[j * 4 + 2 + d];
      EXPECT_NEAR(l[i * 3 + j], dot, 1e-12);
    }
  // Attention output against a direct softmax(qk^T/sqrt(d)) v.
  const std::vector<double> o = r.out.to_host_f64();
  for (int h = 0; h < 2; ++h)
    for (int i = 0; i < 2; ++i) {
      double s[3], z = 0;
      for (int j = 0; j < 3; ++j) {
        double dot = 0;
        for (int d = 0; d < 2; ++d) dot += q[i * 4 + h * 2 + d] * k[j * 4 + h * 2 + d];
        s[j] = std::exp(dot / std::sqrt(2.0));
        z += s[j];
      }
      for (int d = 0; d < 2; ++d) {
        double acc = 0;
        for (int j = 0; j < 3; ++j) acc += s[j] / z * k[j * 4 + h * 2 + d];
        EXPECT_NEAR(o[i * 4 + h * 2 + d], acc, 1e-9);  // the kernel scale is fp32
      }
    }
}

TEST(Ops, WindowSoftArgmaxOfAPeakIsItsPosition) {
  cpu::CpuBackend be(1);
  std::vector<float> s(5 * 6, 0.f);
  s[3 * 6 + 4] = 10.f;  // row 3, column 4
  s[0] = 9.f;           // outside the window: ignored
  Tensor S = Tensor::from_host(be, {1, 5, 6}, std::span<const float>(s));
  std::vector<float> uv = window_soft_argmax(S, 1, 0.01f).to_host();
  EXPECT_NEAR(uv[0], 4.f, 1e-4);
  EXPECT_NEAR(uv[1], 3.f, 1e-4);
  std::vector<float> full = soft_argmax(S, 100.f).to_host();  // nearly uniform
  EXPECT_NEAR(full[0], 2.5f, 0.05f);
  EXPECT_NEAR(full[1], 2.0f, 0.05f);
}

TEST(Ops, ExpLogAndDivAgainstHandValues) {
  cpu::CpuBackend be(1);
  const std::vector<double> av{1.0, 2.0, 0.5, -3.0, 4.0, 9.0}, bv{2.0, -4.0, 0.25};
  Tensor a = Tensor::from_host(be, {2, 3}, std::span<const double>(av)).requires_grad_();
  Tensor b = Tensor::from_host(be, {3}, std::span<const double>(bv)).requires_grad_();
  Tensor q = div(a, b);  // b broadcast over the rows
  const std::vector<double> expect_q{0.5, -0.5, 2.0, -1.5, -1.0, 36.0};
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(q.to_host_f64()[i], expect_q[i]);
  backward(sum(sum(q, 1), 0));
  // d/da = 1/b per column; d/db_j = -sum_i a_ij / b_j^2.
  const std::vector<double> ga = a.grad().to_host_f64(), gb = b.grad().to_host_f64();
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(ga[i], 1.0 / bv[i % 3]);
  EXPECT_DOUBLE_EQ(gb[0], -(1.0 - 3.0) / 4.0);
  EXPECT_DOUBLE_EQ(gb[1], -(2.0 + 4.0) / 16.0);
  EXPECT_DOUBLE_EQ(gb[2], -(0.5 + 9.0) / 0.0625);

  const std::vector<double> xv{0.0, 1.0, -2.0};
  Tensor x = Tensor::from_host(be, {3}, std::span<const double>(xv)).requires_grad_();
  Tensor e = exp(x);
  EXPECT_DOUBLE_EQ(e.to_host_f64()[0], 1.0);
  EXPECT_DOUBLE_EQ(e.to_host_f64()[1], std::exp(1.0));
  Tensor l = log(e);  // log(exp(x)) = x, gradient 1
  backward(sum(l, 0));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(l.to_host_f64()[i], xv[i], 1e-15);
    EXPECT_NEAR(x.grad().to_host_f64()[i], 1.0, 1e-15);
  }
  const std::vector<double> pv{std::exp(2.0), 0.5};
  Tensor p = Tensor::from_host(be, {2}, std::span<const double>(pv)).requires_grad_();
  Tensor lp = log(p);
  EXPECT_DOUBLE_EQ(lp.to_host_f64()[0], 2.0);
  backward(sum(lp, 0));
  EXPECT_DOUBLE_EQ(p.grad().to_host_f64()[1], 2.0);  // 1 / 0.5
}

TEST(Ops, PermuteAndTransposeMoveElementsWhereTheIndicesSay) {
  cpu::CpuBackend be(1);
  std::vector<float> v(2 * 3 * 4);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = float(i);
  Tensor x = Tensor::from_host(be, {2, 3, 4}, std::span<const float>(v));
  // y[k][i][j] = x[i][j][k]
  Tensor y = permute(x, {2, 0, 1});
  EXPECT_EQ(y.shape(), (Shape{4, 2, 3}));
  const std::vector<float> h = y.to_host();
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_EQ(h[(k * 2 + i) * 3 + j], v[(i * 3 + j) * 4 + k]);
  Tensor t = transpose(x, -1, 0);  // (4, 3, 2): t[k][j][i] = x[i][j][k]
  EXPECT_EQ(t.shape(), (Shape{4, 3, 2}));
  EXPECT_EQ(t.to_host()[(1 * 3 + 2) * 2 + 1], v[(1 * 3 + 2) * 4 + 1]);
  EXPECT_EQ(transpose(x, 1, 1).to_host(), v);  // identity
  EXPECT_THROW(permute(x, {0, 1}), Error);
  EXPECT_THROW(permute(x, {0, 0, 1}), Error);
  EXPECT_THROW(transpose(x, 0, 3), Error);
}

TEST(Ops, ConcatStacksAlongTheAxis) {
  cpu::CpuBackend be(1);
  const std::vector<float> av{1, 2, 3, 4}, bv{5, 6};
  Tensor a = Tensor::from_host(be, {2, 2}, std::span<const float>(av));
  Tensor b = Tensor::from_host(be, {2, 1}, std::span<const float>(bv));
  EXPECT_EQ(concat({a, b}, 1).to_host(), (std::vector<float>{1, 2, 5, 3, 4, 6}));
  EXPECT_EQ(concat({a, b.view({1, 2})}, 0).to_host(), (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(concat({a, b.view({1, 2})}, 0).shape(), (Shape{3, 2}));
  EXPECT_THROW(concat({a, b}, 0), Error);
  EXPECT_THROW(concat({}, 0), Error);
}

TEST(Ops, MaskedReductionsSkipMaskedElementsAndGiveZeroForEmptyRows) {
  cpu::CpuBackend be(1);
  // x (2, 3, 2) reduced over axis 1 with a (2, 3) mask; the second batch is fully masked.
  const std::vector<double> xv{1, -1, 5, 2, -4, 7, 3, 3, 3, 3, 3, 3};
  const std::vector<int32_t> mv{1, 0, 1, 0, 0, 0};
  auto inputs = [&] {
    return std::pair{Tensor::from_host(be, {2, 3, 2}, std::span<const double>(xv)).requires_grad_(),
                     Tensor::from_host(be, {2, 3}, std::span<const int32_t>(mv))};
  };
  {
    auto [x, m] = inputs();
    Tensor s = masked_sum(x, m, 1);
    EXPECT_EQ(s.to_host_f64(), (std::vector<double>{1 - 4, -1 + 7, 0, 0}));
    backward(sum(sum(s, 1), 0));
    EXPECT_EQ(x.grad().to_host_f64(), (std::vector<double>{1, 1, 0, 0, 1, 1, 0, 0, 0, 0, 0, 0}));
  }
  {
    auto [x, m] = inputs();
    Tensor mu = masked_mean(x, m, 1);
    EXPECT_EQ(mu.to_host_f64(), (std::vector<double>{-1.5, 3, 0, 0}));
    backward(sum(sum(mu, 1), 0));
    EXPECT_EQ(x.grad().to_host_f64(), (std::vector<double>{0.5, 0.5, 0, 0, 0.5, 0.5, 0, 0, 0, 0, 0, 0}));
  }
  {
    auto [x, m] = inputs();
    MaxResult mx = masked_max(x, m, 1);
    EXPECT_EQ(mx.values.to_host_f64(), (std::vector<double>{1, 7, 0, 0}));  // 5 is masked out
    EXPECT_EQ(mx.indices.to_host_i32(), (std::vector<int32_t>{0, 2, -1, -1}));
    backward(sum(sum(mx.values, 1), 0));
    EXPECT_EQ(x.grad().to_host_f64(), (std::vector<double>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0}));
  }
  {
    // A mask of x's own shape: per element.
    auto [x, m] = inputs();
    const std::vector<int32_t> full{0, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 1};
    Tensor mf = Tensor::from_host(be, {2, 3, 2}, std::span<const int32_t>(full));
    EXPECT_EQ(masked_sum(x, mf, 1).to_host_f64(), (std::vector<double>{5, 1, 0, 3}));
    EXPECT_EQ(masked_max(x, mf, 1).indices.to_host_i32(), (std::vector<int32_t>{1, 1, -1, 2}));
    EXPECT_THROW(masked_sum(x, Tensor::zeros(be, {2, 3}, DType::I32), 2), Error);  // neither shape
    EXPECT_THROW(masked_sum(x, Tensor::zeros(be, {2, 3}), 1), Error);               // not i32
  }
}

}  // namespace
}  // namespace trafficloc::tensor
