#pragma once
// The camera renderer: pinhole primary rays against the world, procedural textures in world
// coordinates, a sun with ray-traced shadows, sky light and a sky gradient, and adaptive
// anti-aliasing (pixels on geometry, material or shadow edges get four more rotated-grid
// samples). Also writes the depth image (camera-frame z of the centre sample).
#include <Eigen/Core>
#include <cstddef>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/projection.hpp"
#include "trafficloc/io/image.hpp"
#include "trafficloc/sim/ray_caster.hpp"

namespace trafficloc::sim {

struct Lighting {
  Eigen::Vector3f sun_direction = Eigen::Vector3f(0.3f, 0.2f, 0.93f).normalized();  // to the sun
  Eigen::Vector3f sun_colour = {3.0f, 2.85f, 2.6f};   // linear radiance scale
  Eigen::Vector3f sky_zenith = {0.16f, 0.3f, 0.62f};
  Eigen::Vector3f sky_horizon = {0.62f, 0.72f, 0.82f};
  float exposure = 1.15f;
};

struct RenderOptions {
  bool antialias = true;
  int threads = 2;
};

struct RenderedView {
  RgbImage image;
  DepthMap depth;       // metres; 0 where the centre ray sees the sky
  std::size_t rays = 0; // primary + shadow rays traced
};

// Throws trafficloc::Error for invalid intrinsics.
RenderedView render_view(const RayCaster& world, const Intrinsics& K, const Pose& T_cam_world,
                         const Lighting& lighting, const RenderOptions& options = {});

}  // namespace trafficloc::sim
