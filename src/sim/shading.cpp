#include "shading.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace trafficloc::sim::detail {

using Eigen::Vector3f;

namespace {

inline std::uint32_t hash3(std::int32_t x, std::int32_t y, std::int32_t z) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 0x8da6b343u ^ static_cast<std::uint32_t>(y) * 0xd8163841u ^
                    static_cast<std::uint32_t>(z) * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}
inline float hashf(std::int32_t x, std::int32_t y, std::int32_t z) { return (hash3(x, y, z) >> 8) * (1.f / 16777216.f); }

// Value noise in [0, 1], smooth trilinear interpolation of a random lattice.
float noise(const Vector3f& p) {
  const float fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const int ix = int(fx), iy = int(fy), iz = int(fz);
  const float tx = p.x() - fx, ty = p.y() - fy, tz = p.z() - fz;
  const float sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty), sz = tz * tz * (3 - 2 * tz);
  auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
  const float c00 = lerp(hashf(ix, iy, iz), hashf(ix + 1, iy, iz), sx);
  const float c10 = lerp(hashf(ix, iy + 1, iz), hashf(ix + 1, iy + 1, iz), sx);
  const float c01 = lerp(hashf(ix, iy, iz + 1), hashf(ix + 1, iy, iz + 1), sx);
  const float c11 = lerp(hashf(ix, iy + 1, iz + 1), hashf(ix + 1, iy + 1, iz + 1), sx);
  return lerp(lerp(c00, c10, sy), lerp(c01, c11, sy), sz);
}

// Octaves whose wavelength is below two pixels fade out (they would alias).
float fbm(const Vector3f& p, float base_frequency, int octaves, float footprint) {
  float sum = 0, norm = 0, amp = 1, f = base_frequency;
  for (int o = 0; o < octaves; ++o) {
    const float keep = std::clamp(1.5f - 2.f * f * footprint, 0.f, 1.f);
    sum += amp * keep * (noise(p * f + Vector3f::Constant(17.f * o)) - 0.5f);
    norm += amp;
    amp *= 0.5f, f *= 2.f;
  }
  return 0.5f + sum / norm;  // mean 0.5 whatever the footprint
}

// A filtered grid line: 1 on the joint, 0 elsewhere; its contrast drops as the pixel grows.
float grid_line(float x, float period, float width, float footprint) {
  const float w = std::max(width, footprint);
  const float d = std::abs(x / period - std::round(x / period)) * period;
  const float line = std::clamp(1.f - (d - 0.5f * w) / std::max(footprint, 1e-4f), 0.f, 1.f);
  return line * std::min(1.f, width / w);
}

float fade(float footprint, float scale) { return std::clamp(1.5f - footprint / scale, 0.f, 1.f); }

// Two horizontal axes on the surface (for walls: along the wall and z).
void surface_axes(const Vector3f& p, const Vector3f& n, float& a, float& b) {
  if (std::abs(n.z()) > 0.7f) {
    a = p.x(), b = p.y();
  } else {
    const float h = std::abs(n.x()) > std::abs(n.y()) ? p.y() : p.x();
    a = h, b = p.z();
  }
}

}  // namespace

Vector3f surface_albedo(Material m, const Vector3f& tint, const Vector3f& p, const Vector3f& n,
                        float fp) {
  float a, b;
  surface_axes(p, n, a, b);
  switch (m) {
    case Material::asphalt: {
      const float coarse = fbm(p, 0.08f, 3, fp);
      const float grain = fbm(p, 4.f, 3, fp);
      const float patch = noise(p * 0.05f + Vector3f(3, 1, 0)) > 0.72f ? 0.82f : 1.f;
      return tint * (0.65f + 0.7f * coarse) * (0.85f + 0.3f * grain) * patch;
    }
    case Material::paint_white:
    case Material::paint_yellow: {
      const float wear = std::clamp((noise(p * 1.3f) - 0.55f) * 3.f, 0.f, 0.7f);
      const Vector3f worn = Vector3f(0.12f, 0.12f, 0.12f);
      return tint * (1 - wear) * (0.9f + 0.2f * fbm(p, 3.f, 2, fp)) + worn * wear;
    }
    case Material::curb:
      return tint * (0.85f + 0.3f * fbm(p, 2.f, 3, fp));
    case Material::sidewalk: {
      const float joints = std::max(grid_line(a, 0.6f, 0.02f, fp), grid_line(b, 0.6f, 0.02f, fp));
      const float tile = hashf(int(std::floor(a / 0.6f)), int(std::floor(b / 0.6f)), 7);
      const float var = 1.f + 0.12f * (tile - 0.5f) * fade(fp, 0.3f);
      return tint * var * (0.9f + 0.2f * fbm(p, 1.5f, 3, fp)) * (1.f - 0.35f * joints);
    }
    case Material::stone: {
      const float joints = std::max(grid_line(a, 1.2f, 0.03f, fp), grid_line(b + 0.3f, 0.8f, 0.03f, fp));
      const float slab = hashf(int(std::floor(a / 1.2f)), int(std::floor(b / 0.8f)), 3);
      return tint * (1.f + 0.2f * (slab - 0.5f) * fade(fp, 0.5f)) * (0.9f + 0.2f * fbm(p, 1.f, 3, fp)) *
             (1.f - 0.3f * joints);
    }
    case Material::grass: {
      const float dry = std::clamp((noise(p * 0.06f) - 0.45f) * 2.5f, 0.f, 1.f);
      const Vector3f dry_tint(0.3f, 0.28f, 0.12f);
      const Vector3f base = tint * (1 - 0.5f * dry) + dry_tint * 0.5f * dry;
      return base * (0.65f + 0.7f * fbm(p, 0.7f, 4, fp));
    }
    case Material::field: {
      const std::int32_t cx = int(std::floor(p.x() / 45.f)), cy = int(std::floor(p.y() / 45.f));
      const float kind = hashf(cx, cy, 11);
      const Vector3f crops[4] = {{0.12f, 0.22f, 0.05f}, {0.42f, 0.34f, 0.12f}, {0.22f, 0.15f, 0.08f}, {0.2f, 0.26f, 0.08f}};
      const Vector3f c = crops[std::min(3, int(kind * 4))];
      const float dir = hashf(cx, cy, 5) < 0.5f ? p.x() : p.y();
      const float rows = 0.5f + 0.5f * std::sin(dir * 6.2831853f / 0.8f);
      const float row_contrast = 0.35f * fade(fp, 0.3f);
      return c * (1.f - row_contrast * rows) * (0.7f + 0.6f * fbm(p, 0.3f, 4, fp));
    }
    case Material::dirt:
      return tint * (0.7f + 0.6f * fbm(p, 1.f, 4, fp));
    case Material::plaster: {
      const float stain = fbm(p, 0.3f, 3, fp);
      return tint * (0.85f + 0.25f * stain) * (0.95f + 0.1f * fbm(p, 6.f, 2, fp));
    }
    case Material::brick: {
      const float row = std::floor(b / 0.075f);
      const float shift = std::fmod(row, 2.f) * 0.11f;
      const float mortar = std::max(grid_line(b, 0.075f, 0.012f, fp), grid_line(a + shift, 0.22f, 0.012f, fp));
      const float brick = hashf(int(std::floor((a + shift) / 0.22f)), int(row), 1);
      const Vector3f mortar_c(0.45f, 0.43f, 0.4f);
      const Vector3f c = tint * (1.f + 0.3f * (brick - 0.5f) * fade(fp, 0.08f));
      const float mix = mortar;
      const float mean_mortar = 0.16f * (1.f - fade(fp, 0.05f));  // far away: average share
      const float w = std::max(mix, mean_mortar);
      return (c * (1 - w) + mortar_c * w) * (0.9f + 0.2f * fbm(p, 0.5f, 2, fp));
    }
    case Material::glass:
    case Material::vehicle_glass:
      return tint;
    case Material::door:
      return tint * (0.9f + 0.2f * fbm(p, 2.f, 2, fp));
    case Material::roof_tiles: {
      const float rows = grid_line(p.z(), 0.25f, 0.03f, fp);
      return tint * (0.8f + 0.4f * fbm(p, 1.f, 3, fp)) * (1.f - 0.4f * rows);
    }
    case Material::roof_flat:
      return tint * (0.75f + 0.5f * fbm(p, 0.5f, 4, fp));
    case Material::metal:
      return tint * (0.9f + 0.2f * fbm(p, 1.f, 2, fp));
    case Material::bark:
      return tint * (0.7f + 0.6f * fbm(Vector3f(p.x() * 4, p.y() * 4, p.z() * 0.5f), 1.f, 3, fp));
    case Material::foliage: {
      const float clumps = fbm(p, 1.2f, 4, fp);
      return tint * (0.45f + 1.1f * clumps);
    }
    default:
      return tint;
  }
}

Vector3f sky_radiance(const Vector3f& d, const Lighting& light) {
  const float up = std::max(d.z(), 0.f);
  const float t = std::pow(up, 0.45f);
  Vector3f c = light.sky_horizon * (1 - t) + light.sky_zenith * t;
  if (d.z() < 0) c = light.sky_horizon * 0.8f;  // haze below the horizon
  const float sun = std::max(0.f, d.dot(light.sun_direction));
  c += light.sun_colour * (0.08f * std::pow(sun, 8.f) + 2.f * std::pow(sun, 2000.f));
  return c;
}

float material_gloss(Material m) {
  switch (m) {
    case Material::glass: return 0.45f;
    case Material::vehicle_glass: return 0.4f;
    case Material::vehicle_paint: return 0.12f;
    case Material::metal: return 0.05f;
    default: return 0.f;
  }
}

float material_emission(Material m) {
  return m == Material::lamp ? 0.6f : 0.f;
}

}  // namespace trafficloc::sim::detail
