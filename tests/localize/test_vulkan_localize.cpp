// The localization path on the Vulkan backend (lavapipe under the validation layer, and under
// whatever device profile TRAFFICLOC_DEVICE_PROFILE names: CI runs it under vulkan-minimum)
// against the CPU backend: the shipped model's network outputs on a generated image (tile
// ranking and matches), and a tiny trained model's pose; both again with fp16 storage where
// the device (under its profile) has 16-bit storage buffers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "localize_fixture.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/io/image.hpp"
#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/model/network_input.hpp"
#include "trafficloc/pose/metrics.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::localize {
namespace {

Localization localize_on(Backend& be, const std::string& model_path,
                         model::Precision precision = model::Precision::fp32) {
  const test::LocalizeFixture& f = test::localize_fixture();
  const auto net = model::load_model(be, model_path, precision);
  const io::Dataset data(f.dataset);
  const io::IntersectionRecord rec = data.intersection(f.intersection);
  const PreparedMap map = prepare_map(net->config, data.map(rec));
  return localize(*net, data.image(rec, std::size_t(f.image)), rec.images[std::size_t(f.image)].K, map);
}

// Share of a's matches that b has too, at the same pixel within `px` and the same point.
double shared_matches(const TileMatches& a, const TileMatches& b, double px) {
  if (a.pixels.empty()) return b.pixels.empty() ? 1.0 : 0.0;
  int shared = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    for (std::size_t j = 0; j < b.pixels.size(); ++j)
      if ((a.points[i] - b.points[j]).norm() < 1e-6 && (a.pixels[i] - b.pixels[j]).norm() < px) {
        ++shared;
        break;
      }
  return double(shared) / double(a.pixels.size());
}

TEST(VulkanLocalize, ShippedModelRanksAndMatchesLikeTheCpu) {
  cpu::CpuBackend cpu_be(1);
  vk::VulkanBackend vk_be;
  const std::string model = TRAFFICLOC_SHIPPED_MODEL;
  const Localization c = localize_on(cpu_be, model), v = localize_on(vk_be, model);
  std::printf("device %s%s: %zu / %zu matches, %llu kernels on the host\n", vk_be.context().device().name.c_str(),
              vk_be.context().device().profile.empty() ? "" : (" (" + vk_be.context().device().profile + ")").c_str(),
              c.matches_all.pixels.size(), v.matches_all.pixels.size(),
              static_cast<unsigned long long>(vk_be.context().host_fallback_count()));
  ASSERT_EQ(c.tiles.size(), v.tiles.size());
  ASSERT_FALSE(c.tiles.empty());
  // The same tiles are used, their ranking scores agree to float precision.
  for (std::size_t i = 0; i < c.tiles.size(); ++i) {
    const auto it = std::find_if(v.tiles.begin(), v.tiles.end(), [&](const auto& t) { return t.tile == c.tiles[i].tile; });
    ASSERT_NE(it, v.tiles.end());
    EXPECT_NEAR(it->score, c.tiles[i].score, 1e-3 * std::max(1.0, std::abs(c.tiles[i].score))) << "tile " << c.tiles[i].tile;
    EXPECT_EQ(it->used, c.tiles[i].used) << "tile " << c.tiles[i].tile;
  }
  // Nearly every match is the same point at the same pixel (a near-tie of the coarse argmax
  // may go the other way in fp32 on another backend).
  EXPECT_GT(c.matches_all.pixels.size(), 20u);
  EXPECT_NEAR(double(v.matches_all.pixels.size()), double(c.matches_all.pixels.size()),
              0.02 * double(c.matches_all.pixels.size()) + 1);
  EXPECT_GT(shared_matches(c.matches_all, v.matches_all, 0.05), 0.95);
}

TEST(VulkanLocalize, TrainedTinyModelFindsTheSamePose) {
  const test::LocalizeFixture& f = test::localize_fixture();
  cpu::CpuBackend cpu_be(1);
  vk::VulkanBackend vk_be;
  const Localization c = localize_on(cpu_be, f.trained_model), v = localize_on(vk_be, f.trained_model);
  ASSERT_TRUE(c.ok);
  ASSERT_TRUE(v.ok) << v.pose.reason;
  const io::Dataset data(f.dataset);
  const Pose gt = data.intersection(f.intersection).images[std::size_t(f.image)].T_cam_world;
  const PoseErrors ec = pose_errors(gt, c.pose.T_cam_world), ev = pose_errors(gt, v.pose.T_cam_world);
  std::printf("RRE %.3f / %.3f deg, RTE %.3f / %.3f m (cpu / vulkan)\n", ec.rre_euler_deg, ev.rre_euler_deg, ec.rte_m,
              ev.rte_m);
  EXPECT_LT(ev.rre_euler_deg, 2.0);
  EXPECT_LT(ev.rte_m, 0.5);
  const PoseErrors between = pose_errors(c.pose.T_cam_world, v.pose.T_cam_world);
  EXPECT_LT(between.rre_euler_deg, 0.5);
  EXPECT_LT(between.rte_m, 0.1);
  EXPECT_EQ(c.verdict, v.verdict);
}

// Precision auto: fp16 on GPUs with 16-bit storage buffers (and under a GPU's profile), fp32 on
// lavapipe itself and where the profile has none (vulkan-minimum). fp16 wherever the device
// has it (lavapipe), else fp32: either way the results stay close to the CPU's.
TEST(VulkanLocalize, Fp16StorageMatchesLikeTheCpu) {
  cpu::CpuBackend cpu_be(1);
  vk::VulkanBackend vk_be;
  const std::string model = TRAFFICLOC_SHIPPED_MODEL;
  const vk::DeviceInfo& device = vk_be.context().device();
  const bool f16 = vk_be.supports_f16_storage();
  EXPECT_EQ(vk_be.prefers_f16_storage(), f16 && (device.type != vk::DeviceType::Cpu || !device.profile.empty()));
  EXPECT_EQ(model::load_model(vk_be, model, model::Precision::automatic)->storage(),
            vk_be.prefers_f16_storage() ? tensor::DType::F16 : tensor::DType::F32);
  if (!f16) {
    EXPECT_THROW(model::load_model(vk_be, model, model::Precision::fp16), Error);
  }
  const Localization c = localize_on(cpu_be, model),
                     v = localize_on(vk_be, model, f16 ? model::Precision::fp16 : model::Precision::fp32);
  // fp16 activations move the fine soft-argmax by fractions of a pixel and flip near-tied
  // coarse patches (a whole patch away): most matches stay within a few pixels.
  const double shared_fine = shared_matches(c.matches_all, v.matches_all, 0.5),
               shared = shared_matches(c.matches_all, v.matches_all, 3.0);
  std::printf("storage %s: %zu / %zu matches, %.3f / %.3f of the CPU's within 0.5 / 3 px\n", f16 ? "fp16" : "fp32",
              c.matches_all.pixels.size(), v.matches_all.pixels.size(), shared_fine, shared);
  ASSERT_EQ(c.tiles.size(), v.tiles.size());
  for (std::size_t i = 0; i < c.tiles.size(); ++i) {
    const auto it =
        std::find_if(v.tiles.begin(), v.tiles.end(), [&](const auto& t) { return t.tile == c.tiles[i].tile; });
    ASSERT_NE(it, v.tiles.end());
    EXPECT_NEAR(it->score, c.tiles[i].score, 6e-2 * std::max(1.0, std::abs(c.tiles[i].score)))
        << "tile " << c.tiles[i].tile;
    EXPECT_EQ(it->used, c.tiles[i].used) << "tile " << c.tiles[i].tile;
  }
  EXPECT_NEAR(double(v.matches_all.pixels.size()), double(c.matches_all.pixels.size()),
              0.1 * double(c.matches_all.pixels.size()) + 1);
  EXPECT_GT(shared_fine, 0.8);
  EXPECT_GT(shared, 0.9);
}

// Mixed storage: the trunk (backbone, point encoder, fusion) in fp16, the heads whose outputs
// are ranked, thresholded and soft-argmaxed in f32, reading the trunk through a device cast.
TEST(VulkanLocalize, Fp16StorageKeepsTheHeadsInFloat32) {
  vk::VulkanBackend vk_be;
  if (!vk_be.supports_f16_storage()) {  // vulkan-minimum: no fp16 storage to mix, and it is refused
    EXPECT_THROW(model::load_model(vk_be, TRAFFICLOC_SHIPPED_MODEL, model::Precision::fp16), Error);
    return;
  }
  const auto net = model::load_model(vk_be, TRAFFICLOC_SHIPPED_MODEL, model::Precision::fp16);
  EXPECT_EQ(net->storage(), tensor::DType::F16);
  // The shipped model has the fine context (ModelConfig::fine_context): its head is f32 too.
  const std::vector<std::string> heads{"image_encoder.fine_head.", "frustum_hidden.",    "frustum_out.",
                                       "point_coarse_head.",       "image_coarse_head.", "point_fine_head.",
                                       "fine_context_head."};
  int f32 = 0, f16 = 0;
  for (const nn::Module::Named& n : net->named_parameters()) {
    const bool head =
        std::any_of(heads.begin(), heads.end(), [&](const std::string& h) { return n.name.starts_with(h); });
    EXPECT_EQ(n.tensor->dtype(), head ? tensor::DType::F32 : tensor::DType::F16) << n.name;
    (head ? f32 : f16) += 1;
  }
  EXPECT_EQ(f32, 13) << "six linear heads (one without a bias) and the fine convolution";
  EXPECT_GT(f16, 100);
  const test::LocalizeFixture& f = test::localize_fixture();
  const io::Dataset data(f.dataset);
  const io::IntersectionRecord rec = data.intersection(f.intersection);
  const PreparedMap map = prepare_map(net->config, data.map(rec));
  const RgbImage image = data.image(rec, std::size_t(f.image));
  const model::ImageWindow win = model::network_window(image.width, image.height, net->config);
  tensor::NoGradGuard no_grad;
  const model::EncodedImage enc = net->encode_image(model::image_tensor(
      vk_be, crop_resize(image, win.x0, win.y0, win.w, win.h, net->config.image_width, net->config.image_height),
      net->storage()));
  EXPECT_EQ(enc.tokens.dtype(), tensor::DType::F16);
  EXPECT_EQ(enc.fine_map.dtype(), tensor::DType::F32);
  const model::TileOutput t = net->match_tile(enc, map.inputs.front(), false);
  for (const tensor::Tensor* out : {&t.frustum_logits, &t.similarity, &t.point_fine})
    EXPECT_EQ(out->dtype(), tensor::DType::F32);
}

TEST(VulkanLocalize, Fp16StorageFindsTheSamePose) {
  const test::LocalizeFixture& f = test::localize_fixture();
  cpu::CpuBackend cpu_be(1);
  vk::VulkanBackend vk_be;
  const Localization c = localize_on(cpu_be, f.trained_model),
                     v = localize_on(vk_be, f.trained_model,
                                     vk_be.supports_f16_storage() ? model::Precision::fp16 : model::Precision::fp32);
  ASSERT_TRUE(v.ok) << v.pose.reason;
  const PoseErrors between = pose_errors(c.pose.T_cam_world, v.pose.T_cam_world);
  std::printf("storage %s: %.3f deg, %.3f m from the CPU's pose\n", vk_be.supports_f16_storage() ? "fp16" : "fp32",
              between.rre_euler_deg, between.rte_m);
  EXPECT_LT(between.rre_euler_deg, 0.5);
  EXPECT_LT(between.rte_m, 0.1);
  EXPECT_EQ(c.verdict, v.verdict);
}

}  // namespace
}  // namespace trafficloc::localize
