#include "trafficloc/sim/material.hpp"

namespace trafficloc::sim {

float lidar_reflectivity(Material m) {
  switch (m) {
    case Material::asphalt: return 0.12f;
    case Material::paint_white: return 0.75f;
    case Material::paint_yellow: return 0.65f;
    case Material::curb: return 0.35f;
    case Material::sidewalk: return 0.3f;
    case Material::grass: return 0.45f;
    case Material::field: return 0.4f;
    case Material::dirt: return 0.3f;
    case Material::plaster: return 0.4f;
    case Material::brick: return 0.3f;
    case Material::glass: return 0.05f;
    case Material::door: return 0.25f;
    case Material::roof_tiles: return 0.2f;
    case Material::roof_flat: return 0.2f;
    case Material::metal: return 0.5f;
    case Material::lamp: return 0.6f;
    case Material::sign_face: return 0.95f;  // retro-reflective sheeting
    case Material::bark: return 0.25f;
    case Material::foliage: return 0.5f;
    case Material::vehicle_paint: return 0.45f;
    case Material::vehicle_glass: return 0.05f;
    case Material::rubber: return 0.05f;
    case Material::cloth: return 0.3f;
    case Material::skin: return 0.35f;
    case Material::stone: return 0.35f;
    case Material::count: break;
  }
  return 0.3f;
}

const char* material_name(Material m) {
  static const char* names[] = {"asphalt", "paint_white", "paint_yellow", "curb", "sidewalk",
                                "grass", "field", "dirt", "plaster", "brick", "glass", "door",
                                "roof_tiles", "roof_flat", "metal", "lamp", "sign_face", "bark",
                                "foliage", "vehicle_paint", "vehicle_glass", "rubber", "cloth",
                                "skin", "stone"};
  const auto i = static_cast<unsigned>(m);
  return i < static_cast<unsigned>(Material::count) ? names[i] : "unknown";
}

}  // namespace trafficloc::sim
