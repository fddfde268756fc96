#include "trafficloc/sim/look.hpp"

#include <cmath>

#include "trafficloc/core/error.hpp"

namespace trafficloc::sim {

const std::vector<Look>& looks() {
  static const std::vector<Look> all = [] {
    std::vector<Look> v;
    Look clear;
    clear.name = "clear";
    clear.description = "sun at 30-65 deg, blue sky, clean pixels (the default)";
    v.push_back(clear);

    Look overcast;
    overcast.name = "overcast";
    overcast.description = "a weak diffuse sun (faint shadows), grey sky, brighter exposure";
    overcast.sun_strength = 0.12f;
    overcast.sky_zenith = {0.52f, 0.54f, 0.57f};
    overcast.sky_horizon = {0.66f, 0.67f, 0.69f};
    overcast.exposure = 1.7f;
    v.push_back(overcast);

    Look dusk;
    dusk.name = "dusk";
    dusk.description = "a low orange sun (10 deg, long shadows), dark blue sky, warm horizon";
    dusk.sun_elevation_deg = 10;
    dusk.sun_tint = {1.0f, 0.6f, 0.3f};
    dusk.sky_zenith = {0.09f, 0.12f, 0.27f};
    dusk.sky_horizon = {0.80f, 0.52f, 0.36f};
    dusk.exposure = 1.5f;
    v.push_back(dusk);

    Look cctv;
    cctv.name = "cctv";
    cctv.description = "the default lighting through a cheap camera: blur, sensor noise, JPEG at quality 50";
    cctv.camera.blur_sigma = 0.9;
    cctv.camera.noise_sigma = 3.0;
    cctv.camera.jpeg_quality = 50;
    v.push_back(cctv);
    return v;
  }();
  return all;
}

const Look& look_named(const std::string& name) {
  std::string names;
  for (const Look& l : looks()) {
    if (l.name == name) return l;
    names += (names.empty() ? "" : ", ") + l.name;
  }
  TL_CHECK(false, "no look named '" << name << "' (looks: " << names << ")");
  return looks().front();  // not reached
}

Lighting lighting_for(const Look& look, const Eigen::Vector3f& scene_sun) {
  Lighting l;
  l.sun_direction = scene_sun;
  if (look.sun_elevation_deg > 0) {
    const float azimuth = std::atan2(scene_sun.y(), scene_sun.x()), e = look.sun_elevation_deg * float(M_PI / 180);
    l.sun_direction = {std::cos(e) * std::cos(azimuth), std::cos(e) * std::sin(azimuth), std::sin(e)};
  }
  l.sun_colour = l.sun_colour.cwiseProduct(look.sun_tint) * look.sun_strength;
  l.sky_zenith = look.sky_zenith;
  l.sky_horizon = look.sky_horizon;
  l.exposure = look.exposure;
  return l;
}

}  // namespace trafficloc::sim
