#include "trafficloc/sim/capture_protocol.hpp"

#include <cmath>

#include "trafficloc/core/error.hpp"

namespace trafficloc::sim {

const char* split_name(Split s) {
  switch (s) {
    case Split::train: return "train";
    case Split::test: return "test";
    case Split::test_hard: return "test_hard";
  }
  return "unknown";
}

Split split_from_name(const std::string& name) {
  for (Split s : {Split::train, Split::test, Split::test_hard})
    if (name == split_name(s)) return s;
  TL_CHECK(false, "unknown split '" << name << "' (expected train, test or test_hard)");
  return Split::train;
}

const SplitProtocol& CaptureProtocol::of(Split s) const {
  return s == Split::train ? train : s == Split::test ? test : test_hard;
}

Pose camera_pose(const Eigen::Vector3d& centre, double yaw, double pitch) {
  const Eigen::Vector3d forward(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch));
  const Eigen::Vector3d right(std::sin(yaw), -std::cos(yaw), 0.0);
  const Eigen::Vector3d down = forward.cross(right);
  Pose p;
  p.R.row(0) = right.transpose();
  p.R.row(1) = down.transpose();
  p.R.row(2) = forward.transpose();
  p.t = -p.R * centre;
  return p;
}

namespace {

bool blocked(const IntersectionScene& scene, const Eigen::Vector2d& xy, double height) {
  const Eigen::Vector3f c(float(xy.x()), float(xy.y()), float(height));
  for (const auto& b : scene.static_boxes) {
    if (b.base_z + b.size.z() < height - 1.0f) continue;  // low objects are fine below the camera
    if (b.contains(c, 2.5f)) return true;
  }
  for (const auto& b : scene.overhead_boxes)
    if (b.contains(c, 1.5f)) return true;
  return false;
}

}  // namespace

std::vector<CameraView> capture_views(const SplitProtocol& p, Split split, const IntersectionScene* scene) {
  TL_CHECK(p.grid > 0 && p.yaws > 0 && !p.heights.empty() && !p.pitches_deg.empty(),
           "capture protocol of split " << split_name(split) << " is empty");
  std::vector<CameraView> views;
  views.reserve(p.count());
  int group = 0;
  for (int gy = 0; gy < p.grid; ++gy)
    for (int gx = 0; gx < p.grid; ++gx) {
      const Eigen::Vector2d nominal((gx - 0.5 * (p.grid - 1)) * p.spacing, (gy - 0.5 * (p.grid - 1)) * p.spacing);
      for (double h : p.heights) {
        Eigen::Vector2d xy = nominal;
        if (scene && blocked(*scene, xy, h)) {
          // The nearest free spot on rings of growing radius around the grid point.
          bool found = false;
          for (int ring = 1; ring <= 24 && !found; ++ring)
            for (int k = 0; k < 16 && !found; ++k) {
              const double a = 2 * M_PI * k / 16;
              const Eigen::Vector2d c = nominal + 0.5 * ring * Eigen::Vector2d(std::cos(a), std::sin(a));
              if (!blocked(*scene, c, h)) xy = c, found = true;
            }
        }
        for (int y = 0; y < p.yaws; ++y)
          for (double pitch : p.pitches_deg) {
            CameraView v;
            v.split = split;
            v.index = int(views.size());
            v.capture_group = group;
            v.grid_position = nominal;
            v.position = Eigen::Vector3d(xy.x(), xy.y(), h);
            v.height = h;
            v.yaw_deg = p.yaw_offset_deg + 360.0 * y / p.yaws;
            v.pitch_deg = pitch;
            v.T_cam_world = camera_pose(v.position, v.yaw_deg * M_PI / 180.0, pitch * M_PI / 180.0);
            views.push_back(v);
          }
        ++group;
      }
    }
  return views;
}

}  // namespace trafficloc::sim
