#include "trafficloc/localize/guided_matching.hpp"

#include <algorithm>
#include <cmath>

#include "trafficloc/pose/pose_hypotheses.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::localize {

Eigen::Vector2i fine_window_at(const model::ModelConfig& c, double u, double v) {
  const int w = c.window;
  const double fu = (u + 0.5) / c.fine_stride - 0.5, fv = (v + 0.5) / c.fine_stride - 0.5;
  return {std::clamp(int(std::lround(fu)) - w / 2, 0, c.fine_width() - w),
          std::clamp(int(std::lround(fv)) - w / 2, 0, c.fine_height() - w)};
}

TileMatches guided_matches(const model::TrafficLocNet& net, const model::EncodedImage& image, const GuidedTile& tile,
                           const Pose& T, const Intrinsics& K, const NetworkCrop& crop, const GuidedOptions& o) {
  const model::ModelConfig& c = net.config;
  const Intrinsics Kn = crop.to_network(K);
  std::vector<int32_t> rows;
  std::vector<Eigen::Vector2i> top_left;
  std::vector<Eigen::Vector3d> world;
  const auto& centres = tile.input->groups.centres;
  for (std::size_t g = 0; g < centres.size(); ++g) {
    if (tile.in_frustum[g] < o.min_in_frustum) continue;
    const Eigen::Vector3d X = tile.normalisation->to_world(centres[g]).cast<double>();
    const Eigen::Vector3d x = T * X;
    if (!(x.z() > o.min_depth)) continue;
    const double u = Kn.fx * x.x() / x.z() + Kn.cx, v = Kn.fy * x.y() / x.z() + Kn.cy;
    if (!(u >= 0 && v >= 0 && u <= c.image_width - 1 && v <= c.image_height - 1)) continue;
    rows.push_back(int32_t(g));
    top_left.push_back(fine_window_at(c, u, v));
    world.push_back(X);
  }
  TileMatches out;
  if (rows.empty()) return out;
  tensor::NoGradGuard no_grad;
  const std::vector<float> fine =
      tensor::soft_argmax(net.fine_logits(image, *tile.output, rows, top_left), 1.f).to_host();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double fu = fine[2 * i] + top_left[i].x(), fv = fine[2 * i + 1] + top_left[i].y();
    const double u = (fu + 0.5) * c.fine_stride - 0.5, v = (fv + 0.5) * c.fine_stride - 0.5;
    out.pixels.push_back(crop.to_input(u, v));
    out.points.push_back(world[i]);
    out.quality.push_back(tile.in_frustum[std::size_t(rows[i])]);
  }
  return out;
}

GuidedResult guided_rematch(const model::TrafficLocNet& net, const model::EncodedImage& image,
                            const std::vector<GuidedTile>& tiles, const Pose& start, const Intrinsics& K,
                            const NetworkCrop& crop, const PnpOptions& pnp, const GuidedOptions& o) {
  GuidedResult best;
  best.pose.T_cam_world = start;
  best.pose.K = K;
  best.pose.reason = "guided matching found too few inliers";
  finalise_pose_fields(best.pose);
  Pose pose = start;
  for (int round = 0; round < o.rounds; ++round) {
    TileMatches m;
    for (const GuidedTile& t : tiles) {
      TileMatches add = guided_matches(net, image, t, pose, K, crop, o);
      m.pixels.insert(m.pixels.end(), add.pixels.begin(), add.pixels.end());
      m.points.insert(m.points.end(), add.points.begin(), add.points.end());
      m.quality.insert(m.quality.end(), add.quality.begin(), add.quality.end());
    }
    if (m.pixels.size() < 4) break;
    PoseEstimate e = pose_on_matches(pose, m.pixels, m.points, K, pnp);
    if (!e.ok() || (best.pose.ok() && e.inlier_count() <= best.pose.inlier_count())) break;
    pose = e.T_cam_world;
    best = {std::move(e), std::move(m), round + 1};
  }
  return best;
}

}  // namespace trafficloc::localize
