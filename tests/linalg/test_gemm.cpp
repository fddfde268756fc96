// GEMM on both backends against a double-precision reference: odd shapes, every transpose
// combination, leading dimensions, unaligned offsets, batches, alpha/beta, bias and activations.
#include <algorithm>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc {
namespace {

struct Case {
  GemmDesc d;
  int64_t off_a = 0, off_b = 0, off_c = 0, off_bias = 0;  // in floats
};

double activate(double x, Activation a) {
  if (a == Activation::ReLU) return x > 0 ? x : 0;
  if (a == Activation::GELU) return 0.5 * x * (1 + std::tanh(0.7978845608028654 * (x + 0.044715 * x * x * x)));
  if (a == Activation::HardSwish) return x * std::clamp(x + 3.0, 0.0, 6.0) / 6.0;
  return x;
}

// Runs the case on `be` and checks every element of C (including the untouched ones between
// rows and batches) against a double-precision reference.
void check_case(Backend& be, const Case& cs, uint32_t seed) {
  const GemmDesc& d = cs.d;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  auto random = [&](int64_t n) {
    std::vector<float> v(size_t(std::max<int64_t>(n, 1)));
    for (auto& x : v) x = U(rng);
    return v;
  };
  std::vector<float> a = random(cs.off_a + d.a_extent()), b = random(cs.off_b + d.b_extent()),
                     c = random(cs.off_c + d.c_extent()), bias = random(cs.off_bias + d.bias_extent());
  const int64_t lda = d.lda_or_dense(), ldb = d.ldb_or_dense(), ldc = d.ldc_or_dense();
  std::vector<double> ref(c.begin(), c.end()), bound(c.size(), 0.0);
  for (int64_t bt = 0; bt < d.batch; ++bt)
    for (int64_t m = 0; m < d.M; ++m)
      for (int64_t n = 0; n < d.N; ++n) {
        double s = 0, mag = 0;
        for (int64_t k = 0; k < d.K; ++k) {
          const double av = a[size_t(cs.off_a + bt * d.stride_a + (d.trans_a ? k * lda + m : m * lda + k))];
          const double bv = b[size_t(cs.off_b + bt * d.stride_b + (d.trans_b ? n * ldb + k : k * ldb + n))];
          s += av * bv;
          mag += std::fabs(av * bv);
        }
        const size_t ci = size_t(cs.off_c + bt * d.stride_c + m * ldc + n);
        double v = d.alpha * s + (d.beta != 0 ? d.beta * double(c[ci]) : 0.0);
        if (d.bias == BiasMode::PerRow) v += bias[size_t(cs.off_bias + bt * d.stride_bias + m)];
        if (d.bias == BiasMode::PerColumn) v += bias[size_t(cs.off_bias + bt * d.stride_bias + n)];
        ref[ci] = d.act == Activation::None ? v : double(d.act_scale) * activate(v, d.act);
        bound[ci] = 1e-5 * (std::fabs(d.alpha) * mag + std::fabs(d.beta) + 1.0);
      }
  auto buf = [&](const std::vector<float>& v) {
    auto p = be.allocate(v.size() * 4);
    be.upload(p, v.data(), v.size() * 4);
    return p;
  };
  auto A = buf(a), B = buf(b), C = buf(c), Bias = buf(bias);
  be.gemm(d, BufferSlice(A, size_t(cs.off_a) * 4), BufferSlice(B, size_t(cs.off_b) * 4),
          BufferSlice(C, size_t(cs.off_c) * 4),
          d.bias == BiasMode::None ? BufferSlice() : BufferSlice(Bias, size_t(cs.off_bias) * 4));
  std::vector<float> got(c.size());
  be.download(C, got.data(), got.size() * 4);
  int reported = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    const double err = std::fabs(double(got[i]) - ref[i]);
    if (!(err <= bound[i])) {
      ADD_FAILURE() << be.name() << " M=" << d.M << " N=" << d.N << " K=" << d.K << " ta=" << d.trans_a
                    << " tb=" << d.trans_b << " batch=" << d.batch << " act=" << to_string(d.act)
                    << " bias=" << to_string(d.bias) << ": C[" << i << "] = " << got[i] << ", expected " << ref[i];
      if (++reported > 5) return;
    }
  }
}

std::vector<Case> cases() {
  std::vector<Case> out;
  auto add = [&](int64_t M, int64_t N, int64_t K, bool ta, bool tb) {
    Case c;
    c.d.M = M;
    c.d.N = N;
    c.d.K = K;
    c.d.trans_a = ta;
    c.d.trans_b = tb;
    out.push_back(c);
  };
  add(1, 1, 1, false, false);
  for (bool ta : {false, true})
    for (bool tb : {false, true}) {
      add(7, 13, 5, ta, tb);
      add(31, 17, 37, ta, tb);
      add(64, 128, 64, ta, tb);
      add(1, 67, 3, ta, tb);
    }
  add(129, 257, 19, false, false);
  add(20, 36, 1, false, false);
  add(5, 6, 0, false, false);  // K = 0: C = beta*C + bias
  return out;
}

class GemmTest : public testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const std::string p = GetParam();
    if (p == "cpu") {
      be_ = std::make_unique<cpu::CpuBackend>();
    } else {
      auto v = std::make_unique<vk::VulkanBackend>();
      v->set_gemm_variant(p == "vulkan_texel" ? vk::GemmVariant::Texel : vk::GemmVariant::Storage);
      be_ = std::move(v);
    }
  }
  std::unique_ptr<Backend> be_;
};

TEST_P(GemmTest, PlainShapesAndTransposes) {
  uint32_t seed = 1;
  for (const Case& c : cases()) check_case(*be_, c, seed++);
}

TEST_P(GemmTest, AlphaBetaBiasActivations) {
  uint32_t seed = 100;
  for (Activation act : {Activation::None, Activation::ReLU, Activation::GELU, Activation::HardSwish})
    for (BiasMode bias : {BiasMode::None, BiasMode::PerRow, BiasMode::PerColumn}) {
      Case c;
      c.d = {.M = 19, .N = 23, .K = 11, .alpha = 0.75f, .beta = act == Activation::ReLU ? 0.f : -0.5f,
             .bias = bias, .act = act};
      check_case(*be_, c, seed++);
    }
}

TEST_P(GemmTest, ActivationScaleAndHardSwishTails) {
  // Inputs large enough that hard swish sees both clamps (x < -3, x > 3); the output scale is
  // TF.js's 6 * fp16(1/6).
  uint32_t seed = 300;
  for (Activation act : {Activation::ReLU, Activation::HardSwish}) {
    Case c;
    c.d = {.M = 13, .N = 21, .K = 9, .alpha = 4.f, .bias = BiasMode::PerRow, .act = act, .act_scale = 0.999755859375f};
    check_case(*be_, c, seed++);
  }
}

TEST_P(GemmTest, LeadingDimensionsAndUnalignedOffsets) {
  Case c;
  c.d = {.M = 9, .N = 10, .K = 6, .trans_a = true, .lda = 13, .ldb = 17, .ldc = 12};
  c.off_a = 3;
  c.off_b = 1;
  c.off_c = 5;
  check_case(*be_, c, 7);
  c.d.trans_a = false;
  c.d.trans_b = true;
  c.d.lda = 8;
  c.d.ldb = 11;
  c.d.bias = BiasMode::PerColumn;
  c.off_bias = 2;
  check_case(*be_, c, 8);
}

TEST_P(GemmTest, BatchedStridedAndBroadcast) {
  Case c;
  c.d = {.M = 12, .N = 20, .K = 8, .bias = BiasMode::PerRow, .act = Activation::GELU, .batch = 5};
  c.d.stride_a = 12 * 8;
  c.d.stride_b = 0;  // shared B
  c.d.stride_c = 12 * 20 + 4;
  c.d.stride_bias = 12;
  check_case(*be_, c, 9);
  Case t;
  t.d = {.M = 7, .N = 5, .K = 9, .trans_a = true, .trans_b = true, .batch = 3};
  t.d.stride_a = 9 * 7;
  t.d.stride_b = 5 * 9 + 1;
  t.d.stride_c = 7 * 5;
  check_case(*be_, t, 10);
}

TEST_P(GemmTest, RejectsInconsistentDescriptions) {
  auto A = be_->allocate(64), B = be_->allocate(64), C = be_->allocate(64);
  GemmDesc d{.M = 4, .N = 4, .K = 4};  // needs 64 bytes each: fits
  EXPECT_NO_THROW(be_->gemm(d, A, B, C));
  d.K = 5;  // A and B now too small
  EXPECT_THROW(be_->gemm(d, A, B, C), Error);
  d = {.M = 4, .N = 4, .K = 4, .bias = BiasMode::PerRow};
  EXPECT_THROW(be_->gemm(d, A, B, C), Error);  // bias mode without a bias buffer
  d = {.M = 4, .N = 4, .K = 4, .lda = 2};
  EXPECT_THROW(be_->gemm(d, A, B, C), Error);
  be_->finish();
}

INSTANTIATE_TEST_SUITE_P(Backends, GemmTest, testing::Values("cpu", "vulkan_texel", "vulkan_storage"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace trafficloc
