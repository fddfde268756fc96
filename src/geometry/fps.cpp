#include "trafficloc/geometry/fps.hpp"

#include <bit>
#include <random>

#include "trafficloc/core/error.hpp"

namespace trafficloc {
namespace {

void check_fps_arguments(const std::vector<Eigen::Vector3f>& points, std::size_t m) {
  TL_CHECK(m > 0, "farthest point sampling: asked for 0 points");
  TL_CHECK(m <= points.size(), "farthest point sampling: asked for " << m << " of "
                                                                     << points.size()
                                                                     << " points");
  TL_CHECK(points.size() <= std::size_t(INT32_MAX),
           "farthest point sampling: too many points (" << points.size() << ")");
}

}  // namespace

std::vector<std::uint32_t> farthest_point_sampling_from(const std::vector<Eigen::Vector3f>& points,
                                                        std::size_t m, std::uint32_t start) {
  check_fps_arguments(points, m);
  TL_CHECK(start < points.size(), "farthest point sampling: start " << start
                                                                    << " out of range");
  const std::size_t n = points.size();
  // Structure of arrays so that the inner loops vectorise.
  std::vector<float> xs(n), ys(n), zs(n), nearest(n, std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < n; ++i) {
    TL_CHECK(points[i].allFinite(), "farthest point sampling: point " << i << " is not finite");
    xs[i] = points[i].x();
    ys[i] = points[i].y();
    zs[i] = points[i].z();
  }
  const float* __restrict x = xs.data();
  const float* __restrict y = ys.data();
  const float* __restrict z = zs.data();
  float* __restrict d = nearest.data();

  std::vector<std::uint32_t> selected;
  selected.reserve(m);
  std::vector<bool> taken(n, false);
  std::uint32_t last = start;
  selected.push_back(last);
  taken[last] = true;
  for (std::size_t it = 1; it < m; ++it) {
    const float cx = x[last], cy = y[last], cz = z[last];
    // Squared distances are >= 0, so their bit patterns order like the floats: an integer max
    // reduction, which compilers vectorise without fast-math.
    std::int32_t best_bits = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const float dx = x[i] - cx, dy = y[i] - cy, dz = z[i] - cz;
      const float di = dx * dx + dy * dy + dz * dz;
      const float v = di < d[i] ? di : d[i];
      d[i] = v;
      const std::int32_t bits = std::bit_cast<std::int32_t>(v);
      best_bits = bits > best_bits ? bits : best_bits;
    }
    const float best = std::bit_cast<float>(best_bits);
    std::size_t arg = 0;
    if (best_bits > 0) {
      while (d[arg] != best) ++arg;  // first index holding the maximum
    } else {
      while (taken[arg]) ++arg;  // only duplicates of taken points are left
    }
    last = static_cast<std::uint32_t>(arg);
    selected.push_back(last);
    taken[last] = true;
  }
  return selected;
}

std::vector<std::uint32_t> farthest_point_sampling(const std::vector<Eigen::Vector3f>& points,
                                                   std::size_t m, std::uint64_t seed) {
  check_fps_arguments(points, m);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  return farthest_point_sampling_from(points, m, static_cast<std::uint32_t>(pick(rng)));
}

}  // namespace trafficloc
