#pragma once
// Surface materials of the synthetic world. A material picks the procedural texture of the
// renderer and the LiDAR reflectivity; the per-triangle tint gives the colour within it.
#include <cstdint>

namespace trafficloc::sim {

enum class Material : std::uint8_t {
  asphalt,
  paint_white,
  paint_yellow,
  curb,
  sidewalk,
  grass,
  field,
  dirt,
  plaster,    // building walls: plaster / concrete
  brick,
  glass,      // windows, glass facades, bus stop panels
  door,
  roof_tiles,
  roof_flat,
  metal,      // poles, lamp arms, fences, sign backs
  lamp,       // lamp heads, traffic light lenses
  sign_face,
  bark,
  foliage,
  vehicle_paint,
  vehicle_glass,
  rubber,
  cloth,      // pedestrians
  skin,
  stone,      // walls, plinths, plaza paving
  count
};

// LiDAR reflectivity in [0, 1] (retro-reflective paint high, glass and rubber low).
float lidar_reflectivity(Material m);
const char* material_name(Material m);

}  // namespace trafficloc::sim
