#pragma once
// A look is how the generator renders the same scenes: sun, sky and exposure, and what the
// camera does to the image (blur, noise, JPEG). Every look sees the same geometry, poses and
// LiDAR map, so a split rendered with a look that training never used measures how much of
// the matcher is one renderer's appearance (docs/dataset_format.md lists them).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trafficloc/io/camera_effects.hpp"
#include "trafficloc/sim/renderer.hpp"

namespace trafficloc::sim {

struct Look {
  std::string name, description;
  float sun_strength = 1;                // scales the sun's radiance
  Eigen::Vector3f sun_tint = {1, 1, 1};  // multiplies its colour
  float sun_elevation_deg = 0;           // > 0: replaces the scene's elevation, keeps its azimuth
  Eigen::Vector3f sky_zenith = Lighting{}.sky_zenith, sky_horizon = Lighting{}.sky_horizon;
  float exposure = Lighting{}.exposure;
  CameraEffects camera;
};

// "clear" (the default: what every dataset before looks had), "overcast", "dusk", "cctv".
const std::vector<Look>& looks();
// Throws trafficloc::Error naming the looks for an unknown name.
const Look& look_named(const std::string& name);
// The renderer's lighting for a scene whose sun is at `scene_sun` (unit, towards the sun).
Lighting lighting_for(const Look& look, const Eigen::Vector3f& scene_sun);

}  // namespace trafficloc::sim
