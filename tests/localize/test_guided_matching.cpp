// Guided re-matching through the real network: from a degraded pose (off by degrees and
// metres, as a pose from a few right matches is), fine matching in windows at the projected
// groups of the tiny trained network's image gathers inliers and brings the pose back closer to
// the truth; from a pose facing another way it gathers fewer.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "localize_fixture.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/localize/guided_matching.hpp"
#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/model/network_input.hpp"
#include "trafficloc/pose/metrics.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::localize {
namespace {

Pose turned(const Pose& T, double yaw_deg, const Eigen::Vector3d& shift) {
  // Rotate the camera about the world's z through its centre, then move the centre.
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Vector3d c = -T.R.transpose() * T.t + shift;
  Pose out;
  out.R = T.R * Rz.transpose();
  out.t = -out.R * c;
  return out;
}

TEST(GuidedMatching, RecoversAKnownPoseFromADegradedOne) {
  const test::LocalizeFixture& f = test::localize_fixture();
  cpu::CpuBackend be(1);
  const auto net = model::load_model(be, f.trained_model);
  const model::ModelConfig& c = net->config;
  const io::Dataset data(f.dataset);
  const io::IntersectionRecord rec = data.intersection(f.intersection);
  const io::ImageRecord& ir = rec.images[std::size_t(f.image)];
  const RgbImage image = data.image(rec, std::size_t(f.image));
  const PreparedMap map = prepare_map(c, data.map(rec));

  tensor::NoGradGuard no_grad;
  const model::ImageWindow win = model::network_window(image.width, image.height, c);
  const NetworkCrop crop{double(win.x0), double(win.y0), double(win.w) / c.image_width, double(win.h) / c.image_height,
                         c.image_width,  c.image_height};
  const model::EncodedImage enc = net->encode_image(model::image_tensor(
      be, crop_resize(image, win.x0, win.y0, win.w, win.h, c.image_width, c.image_height), net->storage()));
  std::vector<model::TileOutput> outputs;
  for (const model::TileInput& in : map.inputs) outputs.push_back(net->match_tile(enc, in, false));
  std::vector<GuidedTile> tiles;
  for (std::size_t t = 0; t < map.tiles.size(); ++t) {
    GuidedTile g{&outputs[t], &map.inputs[t], &map.normalisations[t], {}};
    for (float l : outputs[t].frustum_logits.to_host()) g.in_frustum.push_back(float(1 / (1 + std::exp(-l))));
    tiles.push_back(std::move(g));
  }
  PnpOptions pnp;
  pnp.reprojection_threshold = std::max(3.0, 0.01 * image.width);

  const Pose degraded = turned(ir.T_cam_world, 1.5, {0.4, -0.3, 0.1});
  const PoseErrors before = pose_errors(ir.T_cam_world, degraded);
  const GuidedResult g = guided_rematch(*net, enc, tiles, degraded, ir.K, crop, pnp);
  ASSERT_TRUE(g.pose.ok()) << g.pose.reason;
  const PoseErrors after = pose_errors(ir.T_cam_world, g.pose.T_cam_world);
  std::printf("guided: %zu of %zu matches inliers after %d rounds; RRE %.2f -> %.2f deg, RTE %.2f -> %.2f m\n",
              g.pose.inlier_count(), g.matches.pixels.size(), g.rounds, before.rre_euler_deg, after.rre_euler_deg,
              before.rte_m, after.rte_m);
  EXPECT_GE(g.pose.inlier_count(), 20u);
  EXPECT_LT(after.rre_euler_deg, 0.5 * before.rre_euler_deg);
  EXPECT_LT(after.rte_m, 0.5 * before.rte_m);

  // Facing 90 deg away from the truth: the windows hold other surfaces, few inliers.
  const GuidedResult wrong = guided_rematch(*net, enc, tiles, turned(ir.T_cam_world, 90, {0, 0, 0}), ir.K, crop, pnp);
  EXPECT_LT(wrong.pose.ok() ? wrong.pose.inlier_count() : 0, g.pose.inlier_count() / 2);
}

}  // namespace
}  // namespace trafficloc::localize
