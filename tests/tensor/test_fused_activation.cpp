// Convolutions and linear layers with a fused activation (the GEMM epilogue, the depthwise
// kernel) against the same op followed by the activation ops, on the CPU backend and on Vulkan:
// not recorded (the fused kernels run) and recorded (the ops run, gradients flow).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/conv.hpp"
#include "trafficloc/tensor/elementwise.hpp"
#include "trafficloc/tensor/matmul.hpp"
#include "vulkan_fixture.hpp"

namespace trafficloc::tensor::testing {
namespace {

// TF.js's hard swish multiplies by 6 * fp16(1/6) after the activation.
constexpr float kTfjsScale = 0.999755859375f;

struct ConvCase {
  std::string name;
  Shape x, w;
  int stride, padding;
  bool depthwise;
};

std::vector<ConvCase> conv_cases() {
  return {{"conv3x3", {2, 5, 9, 11}, {7, 5, 3, 3}, 1, 1, false},
          {"conv3x3_stride2", {1, 3, 8, 7}, {4, 3, 3, 3}, 2, 1, false},
          {"pointwise", {2, 6, 5, 4}, {9, 6, 1, 1}, 1, 0, false},
          {"depthwise3x3", {2, 4, 9, 11}, {4, 1, 3, 3}, 1, 1, true},
          {"depthwise5x5_stride2", {1, 3, 11, 13}, {3, 1, 5, 5}, 2, 2, true}};
}

Tensor random_tensor(Backend& be, const Shape& s, float amplitude, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-amplitude, amplitude);
  std::vector<float> v(static_cast<std::size_t>(numel_of(s)));
  for (float& x : v) x = u(rng);
  return Tensor::from_host(be, s, std::span<const float>(v));
}

Tensor reference_activation(const Tensor& y, Activation act, float act_scale) {
  Tensor a = act == Activation::ReLU ? relu(y) : act == Activation::GELU ? gelu(y) : hard_swish(y);
  return act_scale == 1.f ? a : scale(a, act_scale);
}

void expect_close(const std::vector<float>& got, const std::vector<float>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  double mag = 1.0;
  for (float w : want) mag = std::max(mag, double(std::abs(w)));
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_NEAR(got[i], want[i], 2e-5 * mag) << what << " element " << i;
}

void check_backend(Backend& be) {
  uint32_t seed = 1;
  for (const ConvCase& c : conv_cases())
    for (Activation act : {Activation::ReLU, Activation::HardSwish, Activation::GELU}) {
      if (c.depthwise && act == Activation::GELU) continue;  // not fused by depthwise_conv2d
      for (float s : {1.f, kTfjsScale}) {
        const std::string what = c.name + " " + to_string(act) + " scale " + std::to_string(s);
        // Amplitude 3: pre-activations reach both hard-swish clamps (x < -3 and x > 3).
        Tensor x = random_tensor(be, c.x, 3.f, seed++), w = random_tensor(be, c.w, 1.f, seed++),
               b = random_tensor(be, {c.w.at(0)}, 1.f, seed++);
        auto conv = [&](const Tensor& xx, const Tensor& ww, const Tensor& bb, Activation a, float sc) {
          return c.depthwise ? depthwise_conv2d(xx, ww, bb, c.stride, c.padding, a, sc)
                             : conv2d(xx, ww, bb, c.stride, c.padding, a, sc);
        };
        const std::vector<float> want =
            reference_activation(conv(x, w, b, Activation::None, 1.f), act, s).to_host();
        expect_close(conv(x, w, b, act, s).to_host(), want, what + " (fused)");

        // Recorded: the unfused ops run, the result is the same and the gradient reaches w.
        Tensor wg = w.clone().requires_grad_();
        Tensor y = conv(x, wg, b, act, s);
        expect_close(y.to_host(), want, what + " (recorded)");
        backward(y);  // seeds ones: the gradient of the sum
        Tensor wr = w.clone().requires_grad_();
        backward(reference_activation(conv(x, wr, b, Activation::None, 1.f), act, s));
        expect_close(wg.grad().to_host(), wr.grad().to_host(), what + " (weight gradient)");
      }
    }
}

// linear(x, w, b, act): rows that are not a multiple of the GEMM tiles, a batch dimension.
void check_linear(Backend& be) {
  uint32_t seed = 100;
  for (Activation act : {Activation::ReLU, Activation::GELU, Activation::HardSwish}) {
    const std::string what = std::string("linear ") + to_string(act);
    Tensor x = random_tensor(be, {3, 37, 20}, 3.f, seed++), w = random_tensor(be, {19, 20}, 0.5f, seed++),
           b = random_tensor(be, {19}, 1.f, seed++);
    const std::vector<float> want = reference_activation(linear(x, w, b), act, 1.f).to_host();
    expect_close(linear(x, w, b, act).to_host(), want, what + " (fused)");
    Tensor wg = w.clone().requires_grad_();
    Tensor y = linear(x, wg, b, act);
    expect_close(y.to_host(), want, what + " (recorded)");
    backward(y);
    Tensor wr = w.clone().requires_grad_();
    backward(reference_activation(linear(x, wr, b), act, 1.f));
    expect_close(wg.grad().to_host(), wr.grad().to_host(), what + " (weight gradient)");
  }
}

TEST(FusedActivation, CpuLinearMatchesTheActivationOps) {
  cpu::CpuBackend be(2);
  check_linear(be);
}

TEST(FusedActivation, VulkanLinearMatchesTheActivationOps) { check_linear(shared_vulkan()); }

TEST(FusedActivation, CpuConvolutionsMatchTheActivationOps) {
  cpu::CpuBackend be(2);
  check_backend(be);
}

TEST(FusedActivation, VulkanConvolutionsMatchTheActivationOps) { check_backend(shared_vulkan()); }

TEST(FusedActivation, DepthwiseRefusesAnActivationItDoesNotFuse) {
  cpu::CpuBackend be(1);
  Tensor x = random_tensor(be, {1, 2, 4, 4}, 1.f, 7), w = random_tensor(be, {2, 1, 3, 3}, 1.f, 8);
  EXPECT_THROW(depthwise_conv2d(x, w, Tensor(), 1, 1, Activation::GELU), Error);
}

}  // namespace
}  // namespace trafficloc::tensor::testing
