// The composite check: two pre-norm transformer layers (self-attention + cross-attention + MLP
// + LayerNorm) trained with Adam on a seeded toy task, on the CPU and the Vulkan backend.
// The loss is computed on the host (Eigen) and its gradient seeded back into backward().
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <random>

#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/nn/layers.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::nn {
namespace {

using namespace tensor;

constexpr int64_t B = 2, L = 7, Lc = 5, C = 16;
constexpr int kSteps = 200;

// Toy task: token i must become context token (i mod Lc) of its own sample; only
// cross-attention can fetch it.
std::vector<float> train(Backend& be, bool use_arena) {
  std::unique_ptr<Arena> arena;
  if (use_arena) arena = std::make_unique<Arena>(be);  // intermediates reuse step 1's memory
  std::mt19937 rng(2024);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> xv(B * L * C), cv(B * Lc * C);
  for (float& v : xv) v = u(rng);
  for (float& v : cv) v = u(rng);
  Eigen::MatrixXf target(B * L, C);
  for (int64_t b = 0; b < B; ++b)
    for (int64_t i = 0; i < L; ++i)
      for (int64_t c = 0; c < C; ++c) target(b * L + i, c) = cv[(b * Lc + i % Lc) * C + c];

  Tensor x = Tensor::from_host(be, {B, L, C}, std::span<const float>(xv));
  Tensor ctx = Tensor::from_host(be, {B, Lc, C}, std::span<const float>(cv));
  TransformerLayer l1(Scope::root(be, 11), C, 2, 32, true), l2(Scope::root(be, 51), C, 2, 32, true);
  Linear head(Scope::root(be, 91), C, C);
  std::vector<Tensor> params = l1.parameters();
  for (const auto& p : l2.parameters()) params.push_back(p);
  for (const auto& p : head.parameters()) params.push_back(p);
  AdamOptions opt;
  opt.lr = 3e-3f;
  Adam adam(params, opt);

  std::vector<float> losses;
  for (int step = 0; step < kSteps; ++step) {
    adam.zero_grad();
    Tensor out = head(l2(l1(x, ctx), ctx));
    // Host loss: mean squared error and its gradient with Eigen.
    const std::vector<float> oh = out.to_host();
    Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> o(oh.data(), B * L, C);
    const Eigen::MatrixXf diff = o - target;
    losses.push_back(diff.squaredNorm() / float(diff.size()));
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> g = diff * (2.f / float(diff.size()));
    backward({{out, Tensor::from_host(be, {B, L, C}, std::span<const float>(g.data(), g.size()))}});
    adam.step();
  }
  if (arena) {
    EXPECT_GT(arena->reuses(), arena->allocations() / 2);
  }
  return losses;
}

TEST(TransformerTraining, LossFallsTenfoldAndBackendsAgree) {
  cpu::CpuBackend cpu_be;
  const std::vector<float> cpu_loss = train(cpu_be, false);
  vk::VulkanBackend vk_be;
  const std::vector<float> vk_loss = train(vk_be, true);
  ASSERT_EQ(cpu_loss.size(), vk_loss.size());
  EXPECT_LT(cpu_loss.back(), cpu_loss.front() / 10) << "cpu: " << cpu_loss.front() << " -> " << cpu_loss.back();
  EXPECT_LT(vk_loss.back(), vk_loss.front() / 10) << "vulkan: " << vk_loss.front() << " -> " << vk_loss.back();
  double worst = 0;
  for (std::size_t i = 0; i < cpu_loss.size(); ++i)
    worst = std::max(worst, std::abs(double(vk_loss[i]) - cpu_loss[i]) / (1e-3 * cpu_loss.front() + 1e-2 * cpu_loss[i]));
  std::printf("worst loss difference: %.3g of the tolerance\n", worst);
  // The curves agree: within 0.1 % of the initial loss plus 1 % of the current one at every step.
  for (std::size_t i = 0; i < cpu_loss.size(); ++i)
    EXPECT_NEAR(vk_loss[i], cpu_loss[i], 1e-3 * cpu_loss.front() + 1e-2 * cpu_loss[i]) << "step " << i;
  std::printf("loss cpu %.4g -> %.4g, vulkan %.4g -> %.4g\n", cpu_loss.front(), cpu_loss.back(),
              vk_loss.front(), vk_loss.back());
}

TEST(TransformerTraining, ForwardAndBackwardRecordIntoOneSubmission) {
  vk::VulkanBackend be;
  TransformerLayer layer(Scope::root(be, 3), C, 2, 32, true);
  std::vector<float> xv(B * L * C, 0.3f), cv(B * Lc * C, -0.1f);
  Tensor x = Tensor::from_host(be, {B, L, C}, std::span<const float>(xv));
  Tensor ctx = Tensor::from_host(be, {B, Lc, C}, std::span<const float>(cv));
  be.finish();
  const uint64_t submits = be.context().submit_count(), fallbacks = be.context().host_fallback_count();
  Tensor y = layer(x, ctx);
  backward(y);  // seeds ones
  // Nothing submitted yet: one command buffer. Under a device profile that cannot bind some
  // kernels' buffers (vulkan-minimum), each host fallback synchronises once at most.
  const uint64_t on_host = be.context().host_fallback_count() - fallbacks;
  EXPECT_LE(be.context().submit_count() - submits, on_host);
  if (on_host == 0) EXPECT_EQ(be.context().submit_count(), submits);
  const std::vector<float> g = layer.mlp.fc2.weight.grad().to_host();
  if (on_host == 0) EXPECT_EQ(be.context().submit_count(), submits + 1);
  for (float v : g) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace trafficloc::nn
