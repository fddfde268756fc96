#include "trafficloc/sim/lidar.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "trafficloc/core/error.hpp"
#include "trafficloc/sim/random.hpp"

namespace trafficloc::sim {

using Eigen::Vector2f;
using Eigen::Vector3f;

std::vector<Vector2f> drive_through_every_road(const IntersectionScene& scene, float reach) {
  const auto& arms = scene.arms;
  const int n = int(arms.size());
  TL_CHECK(n >= 2, "an intersection needs at least two roads");
  auto lane_in = [](const RoadArm& a) { return 0.5f * a.median + 0.5f * a.lane_width; };
  std::vector<Vector2f> path;
  for (int k = 0; k < n; ++k) {
    const RoadArm& a = arms[k];
    const RoadArm& b = arms[(k + 1) % n];
    const float in = lane_in(a), out = lane_in(b);
    path.push_back(reach * a.direction + in * a.normal);
    path.push_back(a.entry * a.direction + in * a.normal);
    // Turn through the junction (right-hand traffic, the next arm counter-clockwise is a left turn).
    path.push_back(0.4f * (a.entry * a.direction + b.entry * b.direction));
    path.push_back(b.entry * b.direction - out * b.normal);
    path.push_back(reach * b.direction - out * b.normal);
  }
  return path;
}

namespace {

struct PathSampler {
  std::vector<Vector2f> pts;
  std::vector<double> cum;
  explicit PathSampler(const std::vector<Vector2f>& p) : pts(p) {
    cum.push_back(0);
    for (std::size_t i = 1; i < pts.size(); ++i) cum.push_back(cum.back() + (pts[i] - pts[i - 1]).norm());
  }
  double length() const { return cum.back(); }
  // Position and heading at arc length s.
  void at(double s, Vector2f& pos, Vector2f& heading) const {
    s = std::clamp(s, 0.0, length());
    std::size_t i = std::upper_bound(cum.begin(), cum.end(), s) - cum.begin();
    i = std::clamp<std::size_t>(i, 1, pts.size() - 1);
    const double seg = std::max(cum[i] - cum[i - 1], 1e-9);
    const float t = float((s - cum[i - 1]) / seg);
    pos = pts[i - 1] + t * (pts[i] - pts[i - 1]);
    heading = (pts[i] - pts[i - 1]).normalized();
  }
};

// Deterministic standard normal from a counter.
float gaussian(std::uint64_t seed, std::uint64_t counter) {
  const std::uint64_t h1 = mix64(seed ^ (counter * 2 + 1)), h2 = mix64(seed ^ (counter * 2 + 2) ^ 0xabcdefull);
  const double u1 = ((h1 >> 11) + 1) * 0x1.0p-53, u2 = (h2 >> 11) * 0x1.0p-53;
  return float(std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2));
}

}  // namespace

PointCloud simulate_lidar_drive(const RayCaster& world, const std::vector<Vector2f>& path,
                                const LidarSettings& st, const Eigen::AlignedBox3f& crop,
                                std::uint64_t seed, int threads, LidarScanStats* stats) {
  TL_CHECK(path.size() >= 2, "the LiDAR path needs at least two points");
  TL_CHECK(st.rotation_hz > 0 && st.points_per_second > 0 && st.channels > 0 && st.speed > 0 && st.range > 0,
           "invalid LiDAR settings");
  const PathSampler sampler(path);
  const double duration = sampler.length() / st.speed;
  const int scans = std::max(1, int(std::floor(duration * st.rotation_hz)));
  const int steps = std::max(1, int(std::lround(st.points_per_second / st.rotation_hz / st.channels)));
  std::vector<float> elevation(st.channels), cos_el(st.channels), sin_el(st.channels);
  for (int c = 0; c < st.channels; ++c) {
    const double e = st.channels == 1 ? st.upper_fov_deg
                                      : st.lower_fov_deg + (st.upper_fov_deg - st.lower_fov_deg) * c / (st.channels - 1);
    elevation[c] = float(e * M_PI / 180);
    cos_el[c] = std::cos(elevation[c]), sin_el[c] = std::sin(elevation[c]);
  }
  threads = std::max(1, threads);
  std::vector<PointCloud> per_scan(scans);
  std::vector<std::size_t> returns(scans, 0);
  auto run_scan = [&](int scan) {
    PointCloud& out = per_scan[scan];
    const std::uint64_t scan_seed = derive_seed(seed, {static_cast<std::uint64_t>(scan)});
    for (int a = 0; a < steps; ++a) {
      const double time = (scan + double(a) / steps) / st.rotation_hz;
      Vector2f pos, heading;
      sampler.at(time * st.speed, pos, heading);
      const float az = float(2 * M_PI * a / steps) + std::atan2(heading.y(), heading.x());
      const float ca = std::cos(az), sa = std::sin(az);
      const Vector3f origin(pos.x(), pos.y(), float(st.mount_height));
      for (int c0 = 0; c0 < st.channels; c0 += 8) {
        Vector3f o[8], d[8];
        bool active[8];
        for (int i = 0; i < 8; ++i) {
          const int c = std::min(c0 + i, st.channels - 1);
          active[i] = c0 + i < st.channels;
          o[i] = origin;
          d[i] = Vector3f(cos_el[c] * ca, cos_el[c] * sa, sin_el[c]);
        }
        RayHit hits[8];
        world.intersect8(o, d, active, 0.3f, hits);
        for (int i = 0; i < 8; ++i) {
          if (!active[i] || !hits[i].hit() || hits[i].t > st.range) continue;
          const std::uint64_t counter = static_cast<std::uint64_t>(a) * st.channels + c0 + i;
          const float r = hits[i].t + float(st.range_noise) * gaussian(scan_seed, counter);
          const Vector3f p = origin + r * d[i];
          ++returns[scan];
          if (!crop.contains(p)) continue;
          const Vector3f n = hits[i].normal.normalized();
          const float incidence = std::abs(n.dot(d[i]));
          const float refl = lidar_reflectivity(world.surface(hits[i]).material);
          out.xyz.push_back(p);
          out.intensity.push_back(refl * (0.4f + 0.6f * incidence) *
                                  float(std::exp(-st.atmosphere_attenuation * hits[i].t)));
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k)
    pool.emplace_back([&, k] {
      for (int s = k; s < scans; s += threads) run_scan(s);
    });
  for (int s = 0; s < scans; s += threads) run_scan(s);
  for (auto& t : pool) t.join();

  PointCloud all;
  std::size_t total = 0;
  for (const auto& p : per_scan) total += p.size();
  all.xyz.reserve(total);
  all.intensity.reserve(total);
  std::size_t ret = 0;
  for (int s = 0; s < scans; ++s) {
    all.xyz.insert(all.xyz.end(), per_scan[s].xyz.begin(), per_scan[s].xyz.end());
    all.intensity.insert(all.intensity.end(), per_scan[s].intensity.begin(), per_scan[s].intensity.end());
    ret += returns[s];
  }
  if (stats) {
    stats->rays = static_cast<std::size_t>(scans) * steps * st.channels;
    stats->returns = ret;
    stats->scans = scans;
    stats->drive_length = sampler.length();
  }
  return all;
}

}  // namespace trafficloc::sim
