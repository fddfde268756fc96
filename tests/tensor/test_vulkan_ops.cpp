// Every op on the Vulkan backend against the CPU backend (fp32 both), forward outputs and
// backward gradients, on random inputs of odd shapes; and the Adam kernel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>

#include "op_cases.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/conv.hpp"
#include "vulkan_fixture.hpp"

namespace trafficloc::tensor::testing {
namespace {

struct RunResult {
  std::vector<std::vector<float>> outputs, grads;
};

RunResult run_case(Backend& be, const OpCase& oc, const std::vector<std::vector<float>>& inputs,
                   uint32_t seed) {
  std::vector<Tensor> xs;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    xs.push_back(Tensor::from_host(be, oc.inputs[i], std::span<const float>(inputs[i])));
    xs.back().requires_grad_();
  }
  std::vector<Tensor> outs = oc.run(xs);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<std::pair<Tensor, Tensor>> seeds;
  RunResult r;
  for (const Tensor& o : outs) {
    std::vector<float> w(static_cast<std::size_t>(o.numel()));
    for (float& x : w) x = u(rng);
    seeds.push_back({o, Tensor::from_host(be, o.shape(), std::span<const float>(w))});
    r.outputs.push_back(o.to_host());
  }
  backward(seeds);
  for (const Tensor& x : xs) r.grads.push_back(x.grad().to_host());
  return r;
}

void expect_close(const std::vector<float>& vk, const std::vector<float>& cpu, double tol,
                  const std::string& what) {
  ASSERT_EQ(vk.size(), cpu.size()) << what;
  double mag = 1.0;
  for (float c : cpu) mag = std::max(mag, double(std::abs(c)));
  for (std::size_t i = 0; i < vk.size(); ++i) {
    ASSERT_TRUE(std::isfinite(vk[i])) << what << " element " << i;
    EXPECT_NEAR(vk[i], cpu[i], tol * mag) << what << " element " << i;
  }
}

class VulkanVsCpu : public ::testing::TestWithParam<OpCase> {};

TEST_P(VulkanVsCpu, ForwardAndBackwardAgree) {
  const OpCase& oc = GetParam();
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> u(float(oc.input_offset - oc.input_scale),
                                          float(oc.input_offset + oc.input_scale));
  std::vector<std::vector<float>> inputs;
  for (const Shape& s : oc.inputs) {
    inputs.emplace_back(static_cast<std::size_t>(numel_of(s)));
    for (float& x : inputs.back()) x = u(rng);
  }
  cpu::CpuBackend cpu_be(1);
  const RunResult ref = run_case(cpu_be, oc, inputs, 7);
  const RunResult got = run_case(shared_vulkan(), oc, inputs, 7);
  ASSERT_EQ(ref.outputs.size(), got.outputs.size());
  for (std::size_t j = 0; j < ref.outputs.size(); ++j)
    expect_close(got.outputs[j], ref.outputs[j], oc.vulkan_tol, oc.name + " output " + std::to_string(j));
  for (std::size_t i = 0; i < ref.grads.size(); ++i)
    expect_close(got.grads[i], ref.grads[i], oc.vulkan_tol, oc.name + " gradient " + std::to_string(i));
  if (oc.name.rfind("conv2d", 0) == 0) {
    // Again with the implicit-GEMM forward (lavapipe defaults to im2col), whose backward
    // expands im2col itself.
    setenv("TRAFFICLOC_CONV2D", "implicit", 1);
    const RunResult imp = run_case(shared_vulkan(), oc, inputs, 7);
    unsetenv("TRAFFICLOC_CONV2D");
    for (std::size_t j = 0; j < ref.outputs.size(); ++j)
      expect_close(imp.outputs[j], ref.outputs[j], oc.vulkan_tol, oc.name + " implicit output");
    for (std::size_t i = 0; i < ref.grads.size(); ++i)
      expect_close(imp.grads[i], ref.grads[i], oc.vulkan_tol, oc.name + " implicit gradient");
  }
}

INSTANTIATE_TEST_SUITE_P(Ops, VulkanVsCpu, ::testing::ValuesIn(op_cases()),
                         [](const ::testing::TestParamInfo<OpCase>& p) { return p.param.name; });

// Inputs uniform in [-1, 1] for every input of the case.
std::vector<std::vector<float>> uniform_inputs(const OpCase& oc, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<std::vector<float>> inputs;
  for (const Shape& sh : oc.inputs) {
    inputs.emplace_back(static_cast<std::size_t>(numel_of(sh)));
    for (float& x : inputs.back()) x = u(rng);
  }
  return inputs;
}

void expect_same_results(const RunResult& got, const RunResult& ref, const OpCase& oc) {
  for (std::size_t j = 0; j < ref.outputs.size(); ++j)
    expect_close(got.outputs[j], ref.outputs[j], oc.vulkan_tol, oc.name + " output");
  for (std::size_t i = 0; i < ref.grads.size(); ++i)
    expect_close(got.grads[i], ref.grads[i], oc.vulkan_tol, oc.name + " gradient");
}

TEST(VulkanOps, DiscreteGpuMemoryPathAgrees) {
  // Device-local buffers with staging copies (the discrete-GPU path): uploads, downloads and
  // fills go through recorded copies, kernels are unchanged.
  vk::ContextOptions o;
  o.force_staging = true;
  vk::VulkanBackend staging(o);
  cpu::CpuBackend cpu_be(1);
  int checked = 0;
  for (const OpCase& oc : op_cases()) {
    if (oc.name != "attention_logits_d4" && oc.name != "layer_norm" && oc.name != "conv2d_pad1" &&
        oc.name != "scatter_max" && oc.name != "slice_rows_odd_offset")
      continue;
    const std::vector<std::vector<float>> inputs = uniform_inputs(oc, 3);
    const RunResult ref = run_case(cpu_be, oc, inputs, 11);
    const RunResult got = run_case(staging, oc, inputs, 11);
    expect_same_results(got, ref, oc);
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

TEST(VulkanOps, MinimumDeviceProfileAgreesThroughItsFallbacks) {
  // Under `vulkan-minimum` (4 storage buffers per stage, 128 invocations, 64K texels) the
  // kernels that bind more buffers run on the host, the others with smaller workgroups and the
  // storage-buffer GEMM: everything must still agree with the CPU backend.
  vk::ContextOptions o;
  o.device_profile = "vulkan-minimum";
  vk::VulkanBackend minimum(o);
  ASSERT_EQ(minimum.context().device().max_storage_buffers_per_stage, 4u);
  cpu::CpuBackend cpu_be(1);
  const std::vector<std::pair<std::string, bool>> cases = {
      // name, whether it needs a fallback
      {"layer_norm", true},         {"attention", true},      {"scatter_max", true},
      {"window_soft_argmax", true}, {"depthwise_pad1", true}, {"add", false},
      {"softmax", false},           {"matmul_tab", false},    {"conv2d_pad1", false}};
  int checked = 0;
  for (const OpCase& oc : op_cases()) {
    auto it = std::find_if(cases.begin(), cases.end(), [&](const auto& c) { return c.first == oc.name; });
    if (it == cases.end()) continue;
    const std::vector<std::vector<float>> inputs = uniform_inputs(oc, 4);
    const uint64_t before = minimum.context().host_fallback_count();
    const RunResult ref = run_case(cpu_be, oc, inputs, 13);
    const RunResult got = run_case(minimum, oc, inputs, 13);
    EXPECT_EQ(minimum.context().host_fallback_count() > before, it->second) << oc.name;
    expect_same_results(got, ref, oc);
    ++checked;
  }
  EXPECT_EQ(checked, int(cases.size()));
}

// Runs conv2d forward on Vulkan with TRAFFICLOC_CONV2D = algo; returns the output and the
// names of the kernels it dispatched.
std::pair<std::vector<float>, std::vector<std::string>> conv_with(const char* algo, const Shape& xs, const Shape& ws,
                                                                  int stride, int pad) {
  setenv("TRAFFICLOC_CONV2D", algo, 1);
  vk::ContextOptions o;
  o.profiling = true;
  vk::VulkanBackend be(o);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  auto random = [&](const Shape& s) {
    std::vector<float> v(size_t(numel_of(s)));
    for (auto& e : v) e = U(rng);
    return Tensor::from_host(be, s, std::span<const float>(v));
  };
  Tensor x = random(xs), w = random(ws), b = random({ws[0]});
  be.finish();
  be.context().profiler().reset();
  NoGradGuard no_grad;
  std::vector<float> out = conv2d(x, w, b, stride, pad).to_host();
  std::vector<std::string> kernels;
  for (const auto& e : be.context().profiler().events()) kernels.push_back(e.name);
  unsetenv("TRAFFICLOC_CONV2D");
  return {out, kernels};
}

TEST(VulkanOps, Conv2dImplicitGemmMatchesIm2col) {
  for (auto [xs, ws, stride, pad] : {std::tuple<Shape, Shape, int, int>{{2, 5, 13, 11}, {20, 5, 3, 3}, 1, 1},
                                     std::tuple<Shape, Shape, int, int>{{1, 3, 9, 10}, {7, 3, 2, 3}, 2, 0}}) {
    const auto [implicit, k1] = conv_with("implicit", xs, ws, stride, pad);
    const auto [explicit_, k2] = conv_with("im2col", xs, ws, stride, pad);
    // Inference with the implicit GEMM: one kernel, no im2col matrix in memory.
    ASSERT_EQ(k1.size(), 1u);
    EXPECT_NE(k1[0].find("nn/conv2d_implicit"), std::string::npos) << k1[0];
    EXPECT_GE(k2.size(), 2u);  // im2col, then the GEMM
    ASSERT_EQ(implicit.size(), explicit_.size());
    for (size_t i = 0; i < implicit.size(); ++i) ASSERT_NEAR(implicit[i], explicit_[i], 2e-5) << i;
  }
}

TEST(VulkanOps, Conv2dRejectsAnUnknownAlgorithm) {
  EXPECT_THROW(conv_with("winograd", {1, 1, 4, 4}, {1, 1, 3, 3}, 1, 1), Error);
  unsetenv("TRAFFICLOC_CONV2D");
}

TEST(VulkanOps, OneSubmitPerForward) {
  // A chain of ops records into one command buffer: nothing is submitted until a download.
  vk::VulkanBackend& be = shared_vulkan();
  be.finish();
  const uint64_t submits = be.context().submit_count();
  const uint64_t dispatches = be.context().dispatch_count();
  std::vector<float> v(6 * 10, 0.25f);
  Tensor x = Tensor::from_host(be, {6, 10}, std::span<const float>(v));
  Tensor y = softmax(gelu(add(x, x)));
  for (int i = 0; i < 5; ++i) y = relu(scale(y, 2.f));
  const uint64_t before_download = be.context().submit_count();
  std::vector<float> out = y.to_host();
  EXPECT_EQ(before_download, submits);                      // recording only, nothing submitted
  EXPECT_EQ(be.context().submit_count() - submits, 1u);    // the download submits it all at once
  EXPECT_GE(be.context().dispatch_count() - dispatches, 13u);  // every op ran as a kernel
  EXPECT_NEAR(out[0], 0.1f * 32.f, 1e-4);
}

// Adam on the host in double precision: `steps` updates of p0 with the constant gradient g0.
std::vector<double> adam_reference(const std::vector<float>& p0, const std::vector<float>& g0,
                                   const nn::AdamOptions& opt, int steps) {
  const std::size_t n = p0.size();
  std::vector<double> p(p0.begin(), p0.end()), m(n, 0.0), v(n, 0.0);
  for (int t = 1; t <= steps; ++t)
    for (std::size_t i = 0; i < n; ++i) {
      double g = g0[i] + (opt.decoupled ? 0.0 : opt.weight_decay * p[i]);
      m[i] = opt.beta1 * m[i] + (1 - opt.beta1) * g;
      v[i] = opt.beta2 * v[i] + (1 - opt.beta2) * g * g;
      const double mh = m[i] / (1 - std::pow(double(opt.beta1), t));
      const double vh = v[i] / (1 - std::pow(double(opt.beta2), t));
      p[i] -= opt.lr * (mh / (std::sqrt(vh) + opt.eps) + (opt.decoupled ? opt.weight_decay * p[i] : 0.0));
    }
  return p;
}

std::vector<float> uniform_values(int64_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> x(static_cast<std::size_t>(n));
  for (auto& e : x) e = u(rng);
  return x;
}

// Seeds w's gradient with g: d/dw sum(w * g) = g.
void set_gradient(Tensor& w, const std::vector<float>& g) {
  w.zero_grad();
  backward(sum(mul(w, Tensor::from_host(w.backend(), {int64_t(g.size())}, std::span<const float>(g))), 0));
}

TEST(Adam, KernelMatchesHostReferenceOnBothBackends) {
  const int64_t n = 37;
  const std::vector<float> p0 = uniform_values(n, 5), g0 = uniform_values(n, 6);
  for (bool decoupled : {false, true}) {
    nn::AdamOptions opt;
    opt.lr = 0.01f;
    opt.weight_decay = 0.1f;
    opt.decoupled = decoupled;
    const std::vector<double> p = adam_reference(p0, g0, opt, 3);
    cpu::CpuBackend cpu_be(1);
    for (Backend* be : {static_cast<Backend*>(&cpu_be), static_cast<Backend*>(&shared_vulkan())}) {
      Tensor w = Tensor::from_host(*be, {n}, std::span<const float>(p0));
      w.requires_grad_();
      nn::Adam adam({w}, opt);
      for (int t = 0; t < 3; ++t) {
        set_gradient(w, g0);
        adam.step();
      }
      const std::vector<float> got = w.to_host();
      for (int64_t i = 0; i < n; ++i) EXPECT_NEAR(got[i], p[i], 1e-5) << be->name() << " element " << i;
    }
  }
}

// A per-parameter learning-rate scale s makes that parameter's updates those of Adam at s x lr
// (the decoupled decay scales with it); the others keep the plain rate.
TEST(Adam, LearningRateScalesApplyPerParameter) {
  const int64_t n = 19;
  const std::vector<float> a0 = uniform_values(n, 7), b0 = uniform_values(n, 8), ga = uniform_values(n, 9),
                           gb = uniform_values(n, 10);
  nn::AdamOptions opt;
  opt.lr = 0.01f;
  opt.weight_decay = 0.05f;
  opt.decoupled = true;
  nn::AdamOptions scaled = opt;
  scaled.lr = 0.04f;
  const std::vector<double> want_a = adam_reference(a0, ga, opt, 3), want_b = adam_reference(b0, gb, scaled, 3);
  cpu::CpuBackend be(1);
  Tensor a = Tensor::from_host(be, {n}, std::span<const float>(a0)),
         b = Tensor::from_host(be, {n}, std::span<const float>(b0));
  a.requires_grad_();
  b.requires_grad_();
  nn::Adam adam({a, b}, opt);
  EXPECT_THROW(adam.set_lr_scales({1.f}), Error);       // one scale per parameter
  EXPECT_THROW(adam.set_lr_scales({1.f, 0.f}), Error);  // and each > 0
  adam.set_lr_scales({1.f, 4.f});
  for (int t = 0; t < 3; ++t) {
    set_gradient(a, ga);
    set_gradient(b, gb);
    adam.step();
  }
  const std::vector<float> got_a = a.to_host(), got_b = b.to_host();
  for (int64_t i = 0; i < n; ++i) {
    EXPECT_NEAR(got_a[i], want_a[i], 1e-5) << "unscaled element " << i;
    EXPECT_NEAR(got_b[i], want_b[i], 1e-5) << "scaled element " << i;
  }
}

}  // namespace
}  // namespace trafficloc::tensor::testing
