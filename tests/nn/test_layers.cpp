// Layers against direct compositions of the ops, the schedules, and no-grad inference.
#include <gtest/gtest.h>

#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/nn/layers.hpp"
#include "trafficloc/nn/schedule.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::nn {
namespace {

using namespace tensor;

TEST(Layers, LinearIsXWtPlusB) {
  cpu::CpuBackend be(1);
  Linear lin(Scope::root(be, 7), 3, 2);
  const std::vector<float> w = lin.weight.to_host();
  for (float v : w) EXPECT_LE(std::abs(v), 1.f / std::sqrt(3.f));
  const std::vector<float> xv{1, 2, 3};
  Tensor x = Tensor::from_host(be, {1, 3}, std::span<const float>(xv));
  const std::vector<float> y = lin(x).to_host();
  for (int o = 0; o < 2; ++o) EXPECT_NEAR(y[o], w[o * 3] + 2 * w[o * 3 + 1] + 3 * w[o * 3 + 2], 1e-6);
  EXPECT_EQ(lin.parameters().size(), 2u);
  clear_tape();
}

TEST(Layers, SameSeedSameWeights) {
  cpu::CpuBackend be(1);
  auto weights = [&](std::uint64_t seed) { return Linear(Scope::root(be, seed), 5, 4).weight.to_host(); };
  EXPECT_EQ(weights(3), weights(3));
  EXPECT_NE(weights(3), weights(4));
}

TEST(Layers, InferenceUnderNoGradRecordsNothing) {
  cpu::CpuBackend be(1);
  TransformerLayer layer(Scope::root(be, 1), 8, 2, 16, true);
  EXPECT_EQ(layer.parameters().size(), 6u + 8u + 8u + 4u);  // 3 norms, 2 attentions, MLP
  Tensor x = Tensor::full(be, {1, 3, 8}, 0.1), c = Tensor::full(be, {1, 4, 8}, -0.2);
  NoGradGuard ng;
  Tensor y = layer(x, c);
  EXPECT_EQ(y.shape(), (Shape{1, 3, 8}));
  EXPECT_EQ(tape_size(), 0u);
  EXPECT_THROW(layer(x), Error);  // cross-attention without a context
}

// A small tree: named parameters follow the module paths, initial values follow the path (not
// the construction order), freezing removes parameters from the trainable list.
struct TwoLayers : Module {
  TwoLayers(const Scope& s, bool reversed)
      : Module(s), first(child(reversed ? "b" : "a"), 4, 3), second(child(reversed ? "a" : "b"), 4, 3) {
    parameter(scale, "scale", {3}, Init::constant(2.f));
  }
  Linear first, second;
  Tensor scale;
};

TEST(Module, NamesPathSeedsAndFreezing) {
  cpu::CpuBackend be(1);
  TwoLayers net(Scope::root(be, 5), false);
  std::vector<std::string> names;
  for (const auto& p : net.named_parameters()) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"scale", "a.weight", "a.bias", "b.weight", "b.bias"}));
  EXPECT_EQ(net.parameter_count(), 3 + 2 * (12 + 3));
  EXPECT_EQ(net.scale.to_host(), (std::vector<float>{2.f, 2.f, 2.f}));
  // "a" gets the same weights whether it is built first or second.
  TwoLayers swapped(Scope::root(be, 5), true);
  EXPECT_EQ(net.first.weight.to_host(), swapped.second.weight.to_host());
  EXPECT_NE(net.first.weight.to_host(), net.second.weight.to_host());
  net.second.set_frozen(true);
  EXPECT_EQ(net.parameters().size(), 3u);
  EXPECT_EQ(net.parameter_count(), 33);
  net.second.set_frozen(false);
  EXPECT_EQ(net.parameters().size(), 5u);
  net.train(false);
  EXPECT_FALSE(net.first.training());
}

TEST(Schedule, StepDecayAndWarmup) {
  EXPECT_FLOAT_EQ(step_decay_lr(5e-4f, 0, 5, 0.5f), 5e-4f);
  EXPECT_FLOAT_EQ(step_decay_lr(5e-4f, 4, 5, 0.5f), 5e-4f);
  EXPECT_FLOAT_EQ(step_decay_lr(5e-4f, 5, 5, 0.5f), 2.5e-4f);
  EXPECT_FLOAT_EQ(step_decay_lr(5e-4f, 12, 5, 0.5f), 1.25e-4f);
  EXPECT_FLOAT_EQ(warmup_lr(1.f, 0, 4), 0.25f);
  EXPECT_FLOAT_EQ(warmup_lr(1.f, 3, 4), 1.f);
  EXPECT_FLOAT_EQ(warmup_lr(1.f, 10, 4), 1.f);
  EXPECT_THROW(step_decay_lr(1.f, 1, 0, 0.5f), Error);
}

TEST(Schedule, LinearDecayReachesZeroAtTheEnd) {
  EXPECT_FLOAT_EQ(linear_decay_lr(2.f, 0, 4), 2.f);
  EXPECT_FLOAT_EQ(linear_decay_lr(2.f, 1, 4), 1.5f);
  EXPECT_FLOAT_EQ(linear_decay_lr(2.f, 3, 4), 0.5f);
  EXPECT_EQ(linear_decay_lr(2.f, 4, 4), 0.f);
  EXPECT_EQ(linear_decay_lr(2.f, 9, 4), 0.f);
  EXPECT_THROW(linear_decay_lr(1.f, 0, 0), Error);
}

}  // namespace
}  // namespace trafficloc::nn
