// The fine context (ModelConfig::fine_context): the fused image tokens fed top-down into the
// fine map. Its head starts at zero, so a model given it matches exactly as the model without
// it; it receives a gradient; its analytic gradient agrees with finite differences; the CPU and
// Vulkan backends agree once it is trained; and the option survives the model config's JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "train_fixture.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/nn/model_file.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/train_step.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::train {
namespace {

model::ModelConfig with_context(model::ModelConfig c) {
  c.fine_context = true;
  return c;
}

struct FineProbe {  // the groups and windows the fine logits are read at
  std::vector<int32_t> rows;
  std::vector<Eigen::Vector2i> top_left;
};

FineProbe probe(const model::ModelConfig& c, int groups) {
  FineProbe p;
  for (int g = 0; g < groups; ++g) {
    p.rows.push_back(g);
    p.top_left.push_back({(g * 7) % (c.fine_width() - c.window), (g * 5) % (c.fine_height() - c.window)});
  }
  return p;
}

std::vector<float> fine_logits(const model::TrafficLocNet& net, const TrainingSample& s, const FineProbe& p) {
  tensor::NoGradGuard ng;
  const model::EncodedImage e = net.encode_image(model::image_tensor(net.backend(), s.image, net.storage()));
  const model::TileOutput t = net.match_tile(e, s.tile, false);
  return net.fine_logits(e, t, p.rows, p.top_left).to_host();
}

// Random values for the context head's weight (its bias stays zero).
void set_context_weight(model::TrafficLocNet& net, std::uint64_t seed, float scale) {
  std::vector<nn::TensorRecord> records = nn::snapshot(net);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-scale, scale);
  for (nn::TensorRecord& r : records)
    if (r.name == "fine_context_head.weight")
      for (float& v : r.values) v = u(rng);
  nn::load_weights(net, records);
}

TEST(FineContext, StartsAsANoOp) {
  const model::ModelConfig cfg = test::tiny_config();
  const TrainingSample s = test::best_view_sample(cfg);
  cpu::CpuBackend be;
  const model::TrafficLocNet plain(nn::Scope::root(be, 4), cfg);
  const model::TrafficLocNet context(nn::Scope::root(be, 4), with_context(cfg));
  ASSERT_FALSE(plain.fine_context_head);
  ASSERT_TRUE(context.fine_context_head);
  const FineProbe p = probe(cfg, 12);
  const std::vector<float> a = fine_logits(plain, s, p), b = fine_logits(context, s, p);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double(std::abs(a[i] - b[i])));
  EXPECT_LT(worst, 1e-4) << "a zero context head changed the fine logits";
  // The other parameters are the same: adding the head did not move any initialisation.
  EXPECT_EQ(plain.named_parameters().size() + 2, context.named_parameters().size());
}

TEST(FineContext, GetsAGradientThatMatchesFiniteDifferences) {
  const model::ModelConfig cfg = with_context(test::tiny_config());
  const TrainingSample s = test::best_view_sample(cfg);
  cpu::CpuBackend be;
  model::TrafficLocNet net(nn::Scope::root(be, 4), cfg);
  std::mt19937_64 rng(1);
  train_step(net, s, {}, rng);  // zero weights still get a gradient: the cells' sum depends on them
  const tensor::Tensor g0 = net.fine_context_head->weight.grad();
  ASSERT_TRUE(g0.defined());
  double norm = 0;
  for (float v : g0.to_host()) norm += double(v) * v;
  EXPECT_GT(norm, 0.0);

  // d/dW of sum(c * logits) for fixed random c, at random nonzero weights, against central
  // differences of a few entries (steps of 1e-2: the CPU backend computes in float).
  set_context_weight(net, 3, 0.05f);
  const FineProbe p = probe(cfg, 6);
  const model::EncodedImage e = net.encode_image(model::image_tensor(be, s.image, net.storage()));
  const std::size_t n_logits = p.rows.size() * std::size_t(cfg.window * cfg.window);
  std::vector<float> c(n_logits);
  std::mt19937_64 crng(5);
  for (float& v : c) v = std::uniform_real_distribution<float>(-1, 1)(crng);
  auto objective = [&]() {
    tensor::NoGradGuard ng;
    const model::TileOutput t = net.match_tile(e, s.tile, false);
    const std::vector<double> l = net.fine_logits(e, t, p.rows, p.top_left).to_host_f64();
    double sum = 0;
    for (std::size_t i = 0; i < l.size(); ++i) sum += double(c[i]) * l[i];
    return sum;
  };
  net.fine_context_head->weight.zero_grad();
  {
    const model::TileOutput t = net.match_tile(e, s.tile, false);
    const tensor::Tensor logits = net.fine_logits(e, t, p.rows, p.top_left);
    tensor::backward(logits, tensor::Tensor::from_host(be, logits.shape(), std::span<const float>(c)));
  }
  const std::vector<double> analytic = net.fine_context_head->weight.grad().to_host_f64();
  const std::size_t n_weights = analytic.size();
  for (std::size_t k : {std::size_t(0), std::size_t(17), n_weights / 2, n_weights - 1}) {
    // Steps of 1e-2: the CPU backend computes in float.
    const double numeric = test::central_difference(net, "fine_context_head.weight", k, 1e-2, objective);
    EXPECT_NEAR(analytic[k], numeric, 2e-2 + 5e-3 * std::abs(numeric)) << "weight entry " << k;
  }
}

TEST(FineContext, BackendsAgreeOnceTrained) {
  const model::ModelConfig cfg = with_context(test::tiny_config());
  const TrainingSample s = test::best_view_sample(cfg);
  cpu::CpuBackend cpu_be;
  model::TrafficLocNet on_cpu(nn::Scope::root(cpu_be, 4), cfg);
  set_context_weight(on_cpu, 3, 0.05f);
  vk::VulkanBackend vk_be;
  model::TrafficLocNet on_vk(nn::Scope::root(vk_be, 4), cfg);
  nn::load_weights(on_vk, nn::snapshot(on_cpu));
  const FineProbe p = probe(cfg, 12);
  const std::vector<float> a = fine_logits(on_cpu, s, p), b = fine_logits(on_vk, s, p);
  const model::TrafficLocNet plain(nn::Scope::root(cpu_be, 4), test::tiny_config());
  const std::vector<float> without = fine_logits(plain, s, p);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0, moved = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, double(std::abs(a[i] - b[i])));
    moved = std::max(moved, double(std::abs(a[i] - without[i])));
  }
  EXPECT_LT(worst, 2e-3) << "largest difference between the backends";
  EXPECT_GT(moved, 0.05) << "a trained context head must change the fine logits";
}

TEST(FineContext, ConfigJson) {
  const model::ModelConfig cfg = test::tiny_config();
  EXPECT_EQ(model::to_json(cfg).find("fine_context"), std::string::npos) << "older configs must stay unchanged";
  EXPECT_TRUE(model::model_config_from_json(model::to_json(with_context(cfg))).fine_context);
  EXPECT_FALSE(model::model_config_from_json(model::to_json(cfg)).fine_context);
  std::string bad = model::to_json(with_context(cfg));
  bad.replace(bad.find("true", bad.find("fine_context")), 4, "\"yes\"");
  EXPECT_THROW(model::model_config_from_json(bad), Error);
}

}  // namespace
}  // namespace trafficloc::train
