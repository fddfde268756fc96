#include "trafficloc/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "shading.hpp"
#include "trafficloc/core/error.hpp"

namespace trafficloc::sim {

using Eigen::Vector3f;

namespace {

struct Sample {
  Vector3f colour = Vector3f::Zero();  // linear radiance
  Vector3f normal = Vector3f::Zero();
  float t = 0;
  std::uint32_t object = 0;
  std::uint8_t material = 255;  // 255: sky
  bool lit = false;
  bool hit() const { return material != 255; }
};

class Tracer {
 public:
  Tracer(const RayCaster& world, const Intrinsics& K, const Pose& T_cam_world, const Lighting& light)
      : world_(world), K_(K), light_(light) {
    R_world_cam_ = T_cam_world.R.transpose().cast<float>();
    centre_ = T_cam_world.centre().cast<float>();
    ambient_sky_ = 0.45f * (light.sky_zenith + light.sky_horizon);
  }

  Vector3f direction(float u, float v) const {
    const Vector3f d_cam((u - float(K_.cx)) / float(K_.fx), (v - float(K_.cy)) / float(K_.fy), 1.f);
    return (R_world_cam_ * d_cam).normalized();
  }
  // Camera-frame z of a unit world direction.
  float z_of(const Vector3f& d) const { return (R_world_cam_.transpose() * d).z(); }

  // Traces up to eight primary rays with their shadow rays.
  void trace8(const Vector3f* dirs, const bool* active, Sample* out, std::size_t& rays) const {
    Vector3f origins[8];
    for (int i = 0; i < 8; ++i) origins[i] = centre_;
    RayHit hits[8];
    world_.intersect8(origins, dirs, active, 0.05f, hits);
    Vector3f shadow_o[8], shadow_d[8];
    bool need_shadow[8];
    float ndl[8];
    for (int i = 0; i < 8; ++i) {
      need_shadow[i] = false;
      out[i] = Sample{};
      if (!active[i]) continue;
      ++rays;
      if (!hits[i].hit()) {
        out[i].colour = detail::sky_radiance(dirs[i], light_);
        continue;
      }
      Vector3f n = hits[i].normal.normalized();
      if (n.dot(dirs[i]) > 0) n = -n;
      const Vector3f p = centre_ + hits[i].t * dirs[i];
      out[i].normal = n;
      out[i].t = hits[i].t;
      const Surface& s = world_.surface(hits[i]);
      out[i].material = static_cast<std::uint8_t>(s.material);
      out[i].object = s.object;
      ndl[i] = n.dot(light_.sun_direction);
      if (ndl[i] > 0) {
        need_shadow[i] = true;
        shadow_o[i] = p + n * (0.004f + 2e-4f * hits[i].t);
        shadow_d[i] = light_.sun_direction;
      } else {
        shadow_o[i] = p, shadow_d[i] = light_.sun_direction;
      }
    }
    bool blocked[8];
    int shadows = 0;
    for (int i = 0; i < 8; ++i) shadows += need_shadow[i];
    if (shadows > 0) world_.occluded8(shadow_o, shadow_d, need_shadow, 0.f, blocked);
    rays += shadows;
    for (int i = 0; i < 8; ++i) {
      if (!active[i] || !out[i].hit()) continue;
      const RayHit& h = hits[i];
      const Surface& s = world_.surface(h);
      const Vector3f& n = out[i].normal;
      const Vector3f p = centre_ + h.t * dirs[i];
      const float cos_view = std::max(std::abs(n.dot(dirs[i])), 0.15f);
      const float footprint = h.t / float(K_.fx) / cos_view;
      const Vector3f albedo = detail::surface_albedo(s.material, s.tint, p, n, footprint);
      const bool lit = need_shadow[i] && !blocked[i];
      out[i].lit = lit;
      const Vector3f ambient = ambient_sky_ * (0.55f + 0.45f * n.z()) +
                               Vector3f(0.12f, 0.11f, 0.09f) * (0.5f - 0.5f * n.z());
      Vector3f c = albedo.cwiseProduct(ambient + (lit ? ndl[i] : 0.f) * light_.sun_colour);
      const float gloss = detail::material_gloss(s.material);
      if (gloss > 0) {
        const Vector3f r = dirs[i] - 2.f * dirs[i].dot(n) * n;
        const float f = gloss * (0.3f + 0.7f * std::pow(1.f - cos_view, 5.f));
        Vector3f env = r.z() > 0 ? detail::sky_radiance(r, light_) : Vector3f(0.12f, 0.12f, 0.12f);
        if (!lit) env = env.cwiseMin(Vector3f::Constant(1.5f));
        c = c * (1.f - f) + env * f;
      }
      c += detail::material_emission(s.material) * s.tint;
      // Aerial perspective
      const float haze = 1.f - std::exp(-h.t / 900.f);
      c = c * (1.f - haze) + light_.sky_horizon * haze;
      out[i].colour = c;
    }
  }

 private:
  const RayCaster& world_;
  Intrinsics K_;
  Lighting light_;
  Eigen::Matrix3f R_world_cam_;
  Vector3f centre_;
  Vector3f ambient_sky_;
};

bool differs(const Sample& a, const Sample& b) {
  if (a.hit() != b.hit()) return true;
  if (!a.hit()) return false;
  if (a.object != b.object || a.material != b.material || a.lit != b.lit) return true;
  if (a.normal.dot(b.normal) < 0.9f) return true;
  return std::abs(a.t - b.t) > 0.04f * std::min(a.t, b.t);
}

std::uint8_t to_srgb8(float linear) {
  const float x = std::clamp(linear, 0.f, 1.f);
  const float s = x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.f / 2.4f) - 0.055f;
  return static_cast<std::uint8_t>(std::lround(s * 255.f));
}

template <class F>
void parallel_rows(int height, int threads, F&& row) {
  threads = std::max(1, threads);
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k)
    pool.emplace_back([&, k] {
      for (int v = k; v < height; v += threads) row(v, k);
    });
  for (int v = 0; v < height; v += threads) row(v, 0);
  for (auto& t : pool) t.join();
}

}  // namespace

RenderedView render_view(const RayCaster& world, const Intrinsics& K, const Pose& T_cam_world,
                         const Lighting& lighting, const RenderOptions& options) {
  TL_CHECK(K.valid(), "render_view: invalid intrinsics " << K.width << "x" << K.height);
  const int W = K.width, H = K.height;
  const int threads = std::max(1, options.threads);
  Tracer tracer(world, K, T_cam_world, lighting);
  std::vector<Sample> centre(static_cast<std::size_t>(W) * H);
  std::vector<std::size_t> rays(threads, 0);
  RenderedView out;
  out.depth.width = W, out.depth.height = H;
  out.depth.depth.assign(centre.size(), 0.f);

  // Pass 1: one ray through every pixel centre.
  parallel_rows(H, threads, [&](int v, int k) {
    for (int u0 = 0; u0 < W; u0 += 8) {
      Vector3f dirs[8];
      bool active[8];
      for (int i = 0; i < 8; ++i) {
        active[i] = u0 + i < W;
        dirs[i] = tracer.direction(float(std::min(u0 + i, W - 1)), float(v));
      }
      Sample s[8];
      tracer.trace8(dirs, active, s, rays[k]);
      for (int i = 0; i < 8 && u0 + i < W; ++i) {
        const std::size_t idx = static_cast<std::size_t>(v) * W + u0 + i;
        centre[idx] = s[i];
        if (s[i].hit()) out.depth.depth[idx] = s[i].t * tracer.z_of(dirs[i]);
      }
    }
  });

  // Pass 2: four more rotated-grid samples on the pixels whose neighbourhood has an edge.
  std::vector<Vector3f> colour(centre.size());
  for (std::size_t i = 0; i < centre.size(); ++i) colour[i] = centre[i].colour;
  if (options.antialias) {
    static const float offsets[4][2] = {{0.125f, 0.375f}, {0.375f, -0.125f}, {-0.125f, -0.375f}, {-0.375f, 0.125f}};
    parallel_rows(H, threads, [&](int v, int k) {
      std::vector<int> edge;
      for (int u = 0; u < W; ++u) {
        const Sample& c = centre[static_cast<std::size_t>(v) * W + u];
        bool e = false;
        if (u > 0) e = e || differs(c, centre[static_cast<std::size_t>(v) * W + u - 1]);
        if (u + 1 < W) e = e || differs(c, centre[static_cast<std::size_t>(v) * W + u + 1]);
        if (v > 0) e = e || differs(c, centre[static_cast<std::size_t>(v - 1) * W + u]);
        if (v + 1 < H) e = e || differs(c, centre[static_cast<std::size_t>(v + 1) * W + u]);
        if (e) edge.push_back(u);
      }
      for (std::size_t e0 = 0; e0 < edge.size(); e0 += 2) {
        Vector3f dirs[8];
        bool active[8];
        for (int i = 0; i < 8; ++i) {
          const std::size_t e = std::min(e0 + i / 4, edge.size() - 1);
          active[i] = e0 + i / 4 < edge.size();
          dirs[i] = tracer.direction(float(edge[e]) + offsets[i % 4][0], float(v) + offsets[i % 4][1]);
        }
        Sample s[8];
        tracer.trace8(dirs, active, s, rays[k]);
        for (int j = 0; j < 2 && e0 + j < edge.size(); ++j) {
          const std::size_t idx = static_cast<std::size_t>(v) * W + edge[e0 + j];
          Vector3f sum = centre[idx].colour;
          for (int q = 0; q < 4; ++q) sum += s[4 * j + q].colour;
          colour[idx] = sum / 5.f;
        }
      }
    });
  }

  out.image = RgbImage(W, H);
  for (std::size_t i = 0; i < colour.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const float x = 1.f - std::exp(-colour[i][c] * lighting.exposure);
      out.image.rgb[3 * i + c] = to_srgb8(x);
    }
  }
  for (auto r : rays) out.rays += r;
  return out;
}

}  // namespace trafficloc::sim
