#include "trafficloc/geometry/projection.hpp"

#include <cmath>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

bool inside_image(const Eigen::Vector2d& pixel, const Intrinsics& K) {
  return pixel.x() >= -0.5 && pixel.x() < K.width - 0.5 && pixel.y() >= -0.5 &&
         pixel.y() < K.height - 0.5;
}

ProjectedPoint project_point(const Eigen::Vector3d& x_world, const Intrinsics& K,
                             const Pose& T_cam_world, const ProjectionOptions& options) {
  const Eigen::Vector3d x_cam = T_cam_world * x_world;
  ProjectedPoint out;
  out.depth = x_cam.z();
  if (!(x_cam.z() > 0)) return out;  // also false for NaN
  out.pixel = {K.fx * x_cam.x() / x_cam.z() + K.cx, K.fy * x_cam.y() / x_cam.z() + K.cy};
  out.in_frustum = x_cam.z() >= options.near && x_cam.z() <= options.far &&
                   inside_image(out.pixel, K);
  return out;
}

std::vector<ProjectedPoint> project_points(const std::vector<Eigen::Vector3f>& x_world,
                                           const Intrinsics& K, const Pose& T_cam_world,
                                           const ProjectionOptions& options) {
  TL_CHECK(K.valid(), "project_points: invalid intrinsics (fx " << K.fx << ", fy " << K.fy
                                                                << ", " << K.width << "x"
                                                                << K.height << ")");
  std::vector<ProjectedPoint> out;
  out.reserve(x_world.size());
  for (const auto& p : x_world)
    out.push_back(project_point(p.cast<double>(), K, T_cam_world, options));
  return out;
}

std::vector<std::uint8_t> visible_in_depth_map(const std::vector<ProjectedPoint>& projected,
                                               const Intrinsics& K, const DepthMap& depth_map,
                                               double margin, DepthTest test) {
  TL_CHECK(depth_map.width == K.width && depth_map.height == K.height &&
               depth_map.depth.size() == std::size_t(depth_map.width) * depth_map.height,
           "visible_in_depth_map: depth map " << depth_map.width << "x" << depth_map.height
                                              << " (" << depth_map.depth.size()
                                              << " values) for a " << K.width << "x"
                                              << K.height << " image");
  std::vector<std::uint8_t> visible(projected.size(), 0);
  for (std::size_t i = 0; i < projected.size(); ++i) {
    const auto& p = projected[i];
    if (!p.in_frustum) continue;
    const int u = std::clamp(static_cast<int>(std::lround(p.pixel.x())), 0, K.width - 1);
    const int v = std::clamp(static_cast<int>(std::lround(p.pixel.y())), 0, K.height - 1);
    const float surface = depth_map.at(u, v);
    const bool no_surface = !(surface > 0.f) || !std::isfinite(surface);
    if (test == DepthTest::not_occluded)
      visible[i] = no_surface || p.depth <= double(surface) + margin;
    else
      visible[i] = !no_surface && std::abs(p.depth - double(surface)) <= margin;
  }
  return visible;
}

}  // namespace trafficloc
