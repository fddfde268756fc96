#pragma once
// Procedural textures (in world coordinates) and the sky model of the renderer.
#include <Eigen/Core>

#include "trafficloc/sim/material.hpp"
#include "trafficloc/sim/renderer.hpp"

namespace trafficloc::sim::detail {

// Linear albedo of a surface at world point p with unit normal n. `footprint` is the size of a
// pixel on the surface (m): detail finer than that fades to its mean (texture anti-aliasing).
Eigen::Vector3f surface_albedo(Material m, const Eigen::Vector3f& tint, const Eigen::Vector3f& p,
                               const Eigen::Vector3f& n, float footprint);

Eigen::Vector3f sky_radiance(const Eigen::Vector3f& d, const Lighting& light);

// Specular reflectance at normal incidence and how glossy the material is (0 = matte).
float material_gloss(Material m);
// Self-emission (lamps, lit signals), as a fraction of the tint.
float material_emission(Material m);

}  // namespace trafficloc::sim::detail
