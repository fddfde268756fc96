// Global gradient-norm clipping: the norm and the scaled gradients against fp64 references computed
// here, the Adam step taken on the scaled gradients against its closed form, nothing touched below
// the limit, the Vulkan backend against the CPU one, and the option carried by the trainer into its
// log and its checkpoint.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/nn/checkpoint.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/grad_clip.hpp"
#include "trafficloc/train/trainer.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"
#include "train_fixture.hpp"

namespace trafficloc::train {
namespace {

using tensor::Tensor;
namespace fs = std::filesystem;

// Two parameters: a small one and one of 5000 values (large enough for the folded sum).
struct Case {
  std::vector<float> a0{0.5f, -1.f, 2.f, 0.f, 1.5f, -0.25f}, ga{3.f, -4.f, 0.f, 1.f, 2.f, -2.f};
  std::vector<float> b0, gb;
  Case() {
    for (int i = 0; i < 5000; ++i) {
      b0.push_back(0.001f * float(i % 13));
      gb.push_back(0.05f * float(i % 7 - 3));
    }
  }
  double norm() const {
    double s = 0;
    for (float g : ga) s += double(g) * g;
    for (float g : gb) s += double(g) * g;
    return std::sqrt(s);
  }
  // Parameters with these gradients on `be`.
  std::vector<Tensor> make(Backend& be) const {
    Tensor a = Tensor::from_host(be, {2, 3}, std::span<const float>(a0));
    Tensor b = Tensor::from_host(be, {5000}, std::span<const float>(b0));
    a.requires_grad_();
    b.requires_grad_();
    a.autograd_meta()->grad = Tensor::from_host(be, {2, 3}, std::span<const float>(ga));
    b.autograd_meta()->grad = Tensor::from_host(be, {5000}, std::span<const float>(gb));
    return {a, b};
  }
};

TEST(GradClip, ScalesToTheLimitAndAdamStepsOnTheScaledGradient) {
  const Case c;
  const double norm = c.norm();  // sqrt(34 + 5000 values)
  cpu::CpuBackend be;
  std::vector<Tensor> params = c.make(be);
  const double limit = norm / 4;
  const ClipResult r = clip_grad_norm(params, limit);
  EXPECT_TRUE(r.clipped);
  EXPECT_NEAR(r.norm, norm, 1e-5 * norm);
  const double f = limit / (norm + 1e-6);
  const std::vector<float> ga = params[0].grad().to_host(), gb = params[1].grad().to_host();
  for (std::size_t i = 0; i < ga.size(); ++i) EXPECT_NEAR(ga[i], c.ga[i] * f, 4e-6);  // fp32 sums
  for (std::size_t i = 0; i < gb.size(); i += 97) EXPECT_NEAR(gb[i], c.gb[i] * f, 1e-7);
  EXPECT_NEAR(grad_norm(params), limit, 1e-5 * limit);

  // First Adam step: m_hat = g, v_hat = g^2, so p -= lr * g / (|g| + eps); eps = 1 makes the step
  // depend on the gradient's scale.
  nn::AdamOptions ao;
  ao.lr = 0.1f;
  ao.eps = 1.f;
  nn::Adam adam(params, ao);
  adam.step();
  const std::vector<float> a = params[0].to_host();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double g = c.ga[i] * f;
    EXPECT_NEAR(a[i], c.a0[i] - 0.1 * g / (std::abs(g) + 1.0), 1e-6) << i;
  }
}

TEST(GradClip, BelowTheLimitNothingChanges) {
  const Case c;
  cpu::CpuBackend be;
  std::vector<Tensor> params = c.make(be);
  const ClipResult r = clip_grad_norm(params, c.norm() * 1.01);
  EXPECT_FALSE(r.clipped);
  EXPECT_NEAR(r.norm, c.norm(), 1e-5 * c.norm());
  EXPECT_EQ(params[0].grad().to_host(), c.ga);
  EXPECT_EQ(params[1].grad().to_host(), c.gb);
  // A parameter without a gradient counts as zero and is left alone.
  Tensor none = Tensor::zeros(be, {4});
  none.requires_grad_();
  params.push_back(none);
  EXPECT_NEAR(grad_norm(params), c.norm(), 1e-5 * c.norm());
  EXPECT_TRUE(clip_grad_norm(params, c.norm() / 2).clipped);
  EXPECT_FALSE(none.grad().defined());
  EXPECT_THROW(clip_grad_norm(params, 0.0), Error);
}

TEST(GradClip, VulkanAgreesWithCpu) {
  const Case c;
  cpu::CpuBackend cpu_be;
  vk::VulkanBackend vk_be;
  std::vector<Tensor> pc = c.make(cpu_be), pv = c.make(vk_be);
  const ClipResult rc = clip_grad_norm(pc, 1.0), rv = clip_grad_norm(pv, 1.0);
  EXPECT_TRUE(rv.clipped);
  EXPECT_NEAR(rv.norm, rc.norm, 1e-5 * rc.norm);
  for (int k = 0; k < 2; ++k) {
    const std::vector<float> a = pc[k].grad().to_host(), b = pv[k].grad().to_host();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-6) << k << " " << i;
  }
}

TEST(GradClip, TrainerLogsTheNormAndKeepsTheLimitInItsCheckpoint) {
  TrainOptions o;
  o.data = test::small_dataset();
  o.out = (fs::temp_directory_path() / ("trafficloc_clip_" + std::to_string(::getpid()))).string();
  fs::remove_all(o.out);
  o.model = test::tiny_config();
  o.epochs = 1;
  o.images_per_tile = 3;  // 9 tiles x 3: more than the 20 steps of a log row
  o.max_intersections = 1;
  o.clip_grad_norm = 1e-3;  // below any real gradient norm: every step is clipped
  o.quiet = true;
  cpu::CpuBackend be;
  const TrainReport rep = train(o, be);
  ASSERT_GE(rep.steps, 20) << "too few steps for a log row";
  // The log: a grad_norm column (the norm before clipping) and the share of clipped steps.
  std::ifstream log(fs::path(o.out) / "log.csv");
  std::string header, row;
  std::getline(log, header);
  std::getline(log, row);
  auto split = [](const std::string& line) {
    std::vector<std::string> v;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) v.push_back(x);
    return v;
  };
  const std::vector<std::string> names = split(header), values = split(row);
  ASSERT_EQ(names.size(), values.size());
  const auto col = [&](const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    EXPECT_NE(it, names.end()) << n;
    return std::stod(values[std::size_t(it - names.begin())]);
  };
  EXPECT_GT(col("grad_norm"), 1e-3);
  EXPECT_TRUE(std::isfinite(col("grad_norm")));
  EXPECT_EQ(col("clipped"), 1.0);
  // The checkpoint's training config holds the limit.
  model::TrafficLocNet net(nn::Scope::root(be, 1), o.model);
  nn::Adam adam(net.parameters(), {});
  const nlohmann::json st =
      nlohmann::json::parse(nn::load_checkpoint((fs::path(o.out) / "last.ckpt").string(), net, adam));
  EXPECT_EQ(st.at("training").at("clip_grad_norm").get<double>(), 1e-3);
  // A negative limit is refused.
  o.clip_grad_norm = -1;
  o.resume = true;
  EXPECT_THROW(train(o, be), Error);
  fs::remove_all(o.out);
}

// The recipe the authors train with is the default (each of these was off before, and nothing
// said so): gradient clipping 0.5, decoupled weight decay 0.05, the coarse cross-entropy, colour
// jitter with the other augmentations.
TEST(TrainDefaults, AreTheAuthorsRecipe) {
  const TrainOptions o;
  EXPECT_EQ(o.clip_grad_norm, 0.5);
  EXPECT_EQ(o.weight_decay, 0.05);
  EXPECT_TRUE(o.losses.coarse_ce);
  EXPECT_TRUE(o.sampling.augment);
  EXPECT_TRUE(o.sampling.colour_jitter);
  EXPECT_EQ(o.sampling.colour.brightness, 0.2);
  EXPECT_EQ(o.sampling.colour.hue, 0.1);
  EXPECT_EQ(o.losses.contrastive.positive_margin, 0.2);
  EXPECT_EQ(o.losses.contrastive.negative_margin, 1.8);
  EXPECT_EQ(o.losses.contrastive.gamma, 10.0);
}

}  // namespace
}  // namespace trafficloc::train
