// Refine blocks (ModelConfig::token_blocks / fine_blocks): trainable residual 3x3 blocks on the
// frozen backbone's tokens and fine map. New blocks are the identity, so a model given them
// matches exactly as the model without them; their analytic gradients agree with finite
// differences; the CPU and Vulkan backends agree once they are trained; and the options survive
// the model config's JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "train_fixture.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/model/trafficloc_net.hpp"
#include "trafficloc/nn/model_file.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::train {
namespace {

model::ModelConfig with_blocks(model::ModelConfig c) {
  c.token_blocks = 1;
  c.fine_blocks = 1;
  return c;
}

struct Outputs {
  tensor::Tensor similarity, fine;  // every group and patch; the fine logits of a few windows
};

Outputs forward(const model::TrafficLocNet& net, const TrainingSample& s) {
  const model::ModelConfig& c = net.config;
  const model::EncodedImage e = net.encode_image(model::image_tensor(net.backend(), s.image, net.storage()));
  const model::TileOutput t = net.match_tile(e, s.tile, false);
  std::vector<int32_t> rows;
  std::vector<Eigen::Vector2i> top_left;
  for (int g = 0; g < 8; ++g) {
    rows.push_back(g);
    top_left.push_back({(g * 7) % (c.fine_width() - c.window), (g * 5) % (c.fine_height() - c.window)});
  }
  return {t.similarity, net.fine_logits(e, t, rows, top_left)};
}

// Both outputs on the host, one after the other.
std::vector<float> outputs(const model::TrafficLocNet& net, const TrainingSample& s) {
  tensor::NoGradGuard ng;
  const Outputs o = forward(net, s);
  std::vector<float> out = o.similarity.to_host();
  const std::vector<float> fine = o.fine.to_host();
  out.insert(out.end(), fine.begin(), fine.end());
  return out;
}

// Random values for the blocks' second convolutions (zero at first).
void set_second_convolutions(model::TrafficLocNet& net, std::uint64_t seed, float scale) {
  std::vector<nn::TensorRecord> records = nn::snapshot(net);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-scale, scale);
  for (nn::TensorRecord& r : records)
    if (r.name.find(".conv2.weight") != std::string::npos && r.name.find("_blocks.") != std::string::npos)
      for (float& v : r.values) v = u(rng);
  nn::load_weights(net, records);
}

double largest_difference(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) worst = std::max(worst, double(std::abs(a[i] - b[i])));
  return worst;
}

TEST(RefineBlocks, StartAsTheIdentity) {
  const model::ModelConfig cfg = test::tiny_config();
  const TrainingSample s = test::best_view_sample(cfg);
  cpu::CpuBackend be;
  const model::TrafficLocNet plain(nn::Scope::root(be, 4), cfg);
  const model::TrafficLocNet refined(nn::Scope::root(be, 4), with_blocks(cfg));
  ASSERT_TRUE(refined.token_blocks && refined.fine_blocks);
  ASSERT_FALSE(plain.token_blocks || plain.fine_blocks);
  EXPECT_LT(largest_difference(outputs(plain, s), outputs(refined, s)), 1e-4) << "identity blocks changed the outputs";
  // Two blocks of two convolutions (weight and bias each); no other initialisation moved.
  EXPECT_EQ(plain.named_parameters().size() + 8, refined.named_parameters().size());
}

TEST(RefineBlocks, GradientsMatchFiniteDifferences) {
  const model::ModelConfig cfg = with_blocks(test::tiny_config());
  const TrainingSample s = test::best_view_sample(cfg);
  cpu::CpuBackend be;
  model::TrafficLocNet net(nn::Scope::root(be, 4), cfg);
  set_second_convolutions(net, 3, 0.05f);
  const std::size_t n = outputs(net, s).size();
  std::vector<float> c(n);
  std::mt19937_64 crng(5);
  for (float& v : c) v = std::uniform_real_distribution<float>(-1, 1)(crng);
  // d/dW of sum(c * outputs) at random weights, against central differences of a few entries of
  // each block's convolutions.
  for (tensor::Tensor* p : {&net.token_blocks->blocks[0]->conv1.weight, &net.token_blocks->blocks[0]->conv2.weight,
                            &net.fine_blocks->blocks[0]->conv1.weight, &net.fine_blocks->blocks[0]->conv2.weight})
    p->zero_grad();
  {
    const Outputs o = forward(net, s);
    const std::size_t ns = std::size_t(o.similarity.numel());
    tensor::backward(
        {{o.similarity, tensor::Tensor::from_host(be, o.similarity.shape(), std::span<const float>(c.data(), ns))},
         {o.fine, tensor::Tensor::from_host(be, o.fine.shape(), std::span<const float>(c.data() + ns, n - ns))}});
  }
  auto objective = [&]() {
    const std::vector<float> o = outputs(net, s);
    double sum = 0;
    for (std::size_t i = 0; i < o.size(); ++i) sum += double(c[i]) * o[i];
    return sum;
  };
  for (const char* name : {"token_blocks.0.conv1.weight", "token_blocks.0.conv2.weight", "fine_blocks.0.conv1.weight",
                           "fine_blocks.0.conv2.weight"}) {
    const nn::Module::Named* named = nullptr;
    const auto params = net.named_parameters();
    for (const auto& q : params)
      if (q.name == name) named = &q;
    ASSERT_NE(named, nullptr) << name;
    const std::vector<double> analytic = named->tensor->grad().to_host_f64();
    double largest = 0;
    for (double g : analytic) largest = std::max(largest, std::abs(g));
    EXPECT_GT(largest, 0.0) << name << " gets no gradient";
    for (std::size_t k : {std::size_t(0), std::size_t(13), analytic.size() / 2, analytic.size() - 1}) {
      // Small steps: a step of 1e-2 moves enough of the 1/4 map's pre-activations across the
      // ReLU's kink to bias the difference by 10 % (the float objective still resolves 1e-3).
      const double numeric = test::central_difference(net, name, k, 1e-3, objective);
      EXPECT_NEAR(analytic[k], numeric, 2e-2 + 5e-3 * std::abs(numeric)) << name << " entry " << k;
    }
  }
}

TEST(RefineBlocks, BackendsAgreeOnceTrained) {
  const model::ModelConfig cfg = with_blocks(test::tiny_config());
  const TrainingSample s = test::best_view_sample(cfg);
  cpu::CpuBackend cpu_be;
  model::TrafficLocNet on_cpu(nn::Scope::root(cpu_be, 4), cfg);
  set_second_convolutions(on_cpu, 3, 0.05f);
  vk::VulkanBackend vk_be;
  model::TrafficLocNet on_vk(nn::Scope::root(vk_be, 4), cfg);
  nn::load_weights(on_vk, nn::snapshot(on_cpu));
  const model::TrafficLocNet plain(nn::Scope::root(cpu_be, 4), test::tiny_config());
  const std::vector<float> a = outputs(on_cpu, s);
  EXPECT_LT(largest_difference(a, outputs(on_vk, s)), 2e-3) << "largest difference between the backends";
  EXPECT_GT(largest_difference(a, outputs(plain, s)), 0.05) << "trained blocks must change the outputs";
}

TEST(RefineBlocks, ConfigJson) {
  const model::ModelConfig cfg = test::tiny_config();
  const std::string plain = model::to_json(cfg);
  EXPECT_EQ(plain.find("token_blocks"), std::string::npos) << "older configs must stay unchanged";
  EXPECT_EQ(plain.find("fine_blocks"), std::string::npos) << "older configs must stay unchanged";
  model::ModelConfig two = cfg;
  two.token_blocks = 2;
  two.fine_blocks = 1;
  const model::ModelConfig back = model::model_config_from_json(model::to_json(two));
  EXPECT_EQ(back.token_blocks, 2);
  EXPECT_EQ(back.fine_blocks, 1);
  EXPECT_EQ(model::model_config_from_json(plain).token_blocks, 0);
  for (const char* bad : {"9", "-1", "\"two\""}) {
    std::string text = model::to_json(two);
    const std::size_t at = text.find("\"token_blocks\":") + 15;
    text.replace(at, 1, bad);
    EXPECT_THROW(model::model_config_from_json(text), Error) << text;
  }
}

}  // namespace
}  // namespace trafficloc::train
