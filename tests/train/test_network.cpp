// The whole network: every trainable parameter receives a gradient from the full loss; a saved
// model loads back bit for bit; the Vulkan and CPU backends agree on the same weights.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>

#include <filesystem>

#include "train_fixture.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/nn/model_file.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/train_step.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::train {
namespace {

namespace fs = std::filesystem;

TrainingSample first_sample(const model::ModelConfig& cfg) { return test::best_view_sample(cfg); }

TEST(Network, EveryParameterGetsAGradient) {
  const model::ModelConfig cfg = test::tiny_config();
  const TrainingSample s = first_sample(cfg);
  ASSERT_GE(s.visible.size(), 10u);
  cpu::CpuBackend be;
  model::TrafficLocNet net(nn::Scope::root(be, 2), cfg);
  std::mt19937_64 rng(1);
  train_step(net, s, {}, rng);
  int checked = 0;
  for (const auto& p : net.named_parameters()) {
    if (!p.tensor->requires_grad()) continue;
    const tensor::Tensor g = p.tensor->grad();
    ASSERT_TRUE(g.defined()) << p.name << " got no gradient";
    double norm = 0;
    for (float v : g.to_host()) norm += double(v) * v;
    EXPECT_GT(norm, 0.0) << p.name << " has an all-zero gradient";
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(Network, SavedModelLoadsBackAndBackendsAgree) {
  const model::ModelConfig cfg = test::tiny_config();
  const TrainingSample s = first_sample(cfg);
  cpu::CpuBackend cpu_be;
  model::TrafficLocNet net(nn::Scope::root(cpu_be, 4), cfg);
  const fs::path file = fs::temp_directory_path() / ("trafficloc_net_" + std::to_string(::getpid()) + ".model");
  model::save_model(net, file.string(), false);
  auto outputs = [&](const model::TrafficLocNet& n) {
    tensor::NoGradGuard ng;
    const model::EncodedImage e = n.encode_image(model::image_tensor(n.backend(), s.image, n.storage()));
    const model::TileOutput t = n.match_tile(e, s.tile, false);
    std::vector<float> v = t.similarity.to_host();
    for (float x : t.frustum_logits.to_host()) v.push_back(x);
    for (float x : t.point_fine.to_host()) v.push_back(x);
    return v;
  };
  const std::vector<float> ref = outputs(net);
  // Same backend: bit for bit.
  const auto again = model::load_model(cpu_be, file.string());
  EXPECT_EQ(outputs(*again), ref);
  // Vulkan (lavapipe here) on the same weights.
  vk::VulkanBackend vk_be;
  const auto on_gpu = model::load_model(vk_be, file.string());
  const std::vector<float> got = outputs(*on_gpu);
  ASSERT_EQ(got.size(), ref.size());
  double worst = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, double(std::abs(got[i] - ref[i])));
  EXPECT_LT(worst, 2e-3) << "largest difference between the backends";
  // A damaged file is refused with a message naming the file.
  fs::resize_file(file, fs::file_size(file) / 2);
  try {
    model::load_model(cpu_be, file.string());
    ADD_FAILURE() << "a truncated model file loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  fs::remove(file);
}

// A small file whose config asks for a huge network (valid checksum, the tiny model's tensors)
// is refused before the network is built: no config can make the reader allocate more values
// than the file holds, and absurd sizes are refused by the config's bounds.
TEST(Network, ConfigThatDoesNotDescribeTheTensorsIsRefusedBeforeAllocating) {
  const model::ModelConfig cfg = test::tiny_config();
  cpu::CpuBackend be;
  model::TrafficLocNet net(nn::Scope::root(be, 4), cfg);
  const std::vector<nn::TensorRecord> tensors = nn::snapshot(net);
  const fs::path file = fs::temp_directory_path() / ("trafficloc_big_config_" + std::to_string(::getpid()) + ".model");
  auto refused = [&](const model::ModelConfig& c, const std::string& says) {
    nn::write_model_file(file.string(), {"weights", model::to_json(c), tensors, ""}, nn::Storage::f16);
    rusage before{}, after{};
    getrusage(RUSAGE_SELF, &before);
    try {
      model::load_model(be, file.string());
      ADD_FAILURE() << "a config that does not fit its tensors loaded";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
    getrusage(RUSAGE_SELF, &after);
    EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 200 * 1024)
        << "peak RSS grew by more than 200 MiB (KiB: " << after.ru_maxrss - before.ru_maxrss << ")";
  };
  model::ModelConfig wide = cfg;
  wide.dim = 2048;  // within the bounds: 2048^2 values per projection, far more than the file holds
  refused(wide, "does not describe");
  wide.dim = 40000;
  refused(wide, "dim 40000 exceeds");
  model::ModelConfig deep = cfg;
  deep.fusion_blocks = 100000;
  refused(deep, "fusion_blocks 100000 exceeds");
  model::ModelConfig big_input = cfg;
  big_input.image_width = 1600;
  big_input.image_height = 1024;
  refused(big_input, "1024 x 1024 pixels");
  model::ModelConfig more_blocks = cfg;
  more_blocks.fusion_blocks = 8;  // within the bounds, eight times the tensors the file has
  refused(more_blocks, "does not describe");
  fs::remove(file);
}

}  // namespace
}  // namespace trafficloc::train
