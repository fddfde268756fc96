// The real training step on the Vulkan backend (lavapipe here) against the CPU backend: the same
// initial weights, the same sample and the same step randomness, a few Adam steps with the gradient
// clipped; each step's losses agree and the loss falls on both.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/grad_clip.hpp"
#include "trafficloc/train/train_step.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"
#include "train_fixture.hpp"

namespace trafficloc::train {
namespace {

namespace fs = std::filesystem;

struct StepsRun {
  std::vector<StepLosses> losses;
  std::vector<ClipResult> clips;
};

StepsRun run_steps(model::TrafficLocNet& net, const TrainingSample& s, int steps, double clip) {
  nn::AdamOptions ao;
  ao.lr = 1e-3f;
  nn::Adam adam(net.parameters(), ao);
  std::mt19937_64 rng(11);
  StepsRun r;
  for (int i = 0; i < steps; ++i) {
    adam.zero_grad();
    r.losses.push_back(train_step(net, s, {}, rng));
    r.clips.push_back(clip_grad_norm(adam.parameters(), clip));
    adam.step();
  }
  return r;
}

TEST(VulkanTraining, StepsAgreeWithCpuAndTheLossFalls) {
  const model::ModelConfig cfg = test::tiny_config();
  const TrainingSample s = test::best_view_sample(cfg);
  ASSERT_GE(s.visible.size(), 10u);
  cpu::CpuBackend cpu_be;
  vk::VulkanBackend vk_be;
  model::TrafficLocNet cpu_net(nn::Scope::root(cpu_be, 6), cfg);
  const fs::path file = fs::temp_directory_path() / ("trafficloc_vktrain_" + std::to_string(::getpid()) + ".model");
  model::save_model(cpu_net, file.string(), false);
  const auto vk_net = model::load_model(vk_be, file.string());
  fs::remove(file);

  const int steps = 6;
  const double clip = 2.0;
  const StepsRun c = run_steps(cpu_net, s, steps, clip);
  const StepsRun v = run_steps(*vk_net, s, steps, clip);
  for (int i = 0; i < steps; ++i) {
    const StepLosses &a = c.losses[std::size_t(i)], &b = v.losses[std::size_t(i)];
    std::printf("step %d  total cpu %.5f vulkan %.5f  |grad| cpu %.4f vulkan %.4f\n", i, a.total(), b.total(),
                c.clips[std::size_t(i)].norm, v.clips[std::size_t(i)].norm);
    EXPECT_EQ(a.pairs, b.pairs);
    const double terms[][2] = {{a.gal, b.gal}, {a.frustum, b.frustum}, {a.coarse, b.coarse},
                               {a.dta, b.dta}, {a.fine_ce, b.fine_ce}, {a.fine_l2, b.fine_l2}};
    for (const auto& t : terms) EXPECT_NEAR(t[1], t[0], 0.01 + 0.01 * std::abs(t[0])) << "step " << i;
    EXPECT_NEAR(v.clips[std::size_t(i)].norm, c.clips[std::size_t(i)].norm, 0.02 * c.clips[std::size_t(i)].norm)
        << "step " << i;
  }
  for (const StepsRun* r : {&c, &v}) EXPECT_LT(r->losses.back().total(), r->losses.front().total());
}

}  // namespace
}  // namespace trafficloc::train
