#include "trafficloc/geometry/tiling.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

std::vector<Tile> make_tiles(const PointCloud& map, const TilingOptions& options) {
  TL_CHECK(!map.empty(), "make_tiles: the map has no points");
  TL_CHECK(std::isfinite(options.size) && options.size > 0.f,
           "make_tiles: tile size must be positive, got " << options.size);
  TL_CHECK(std::isfinite(options.stride) && options.stride > 0.f && options.stride <= options.size,
           "make_tiles: stride must be in (0, size], got " << options.stride << " for size "
                                                           << options.size);
  TL_CHECK(map.size() <= std::numeric_limits<std::uint32_t>::max(),
           "make_tiles: too many points (" << map.size() << ")");
  Eigen::Vector3f lo = map.xyz[0], hi = map.xyz[0];
  for (std::size_t i = 0; i < map.size(); ++i) {
    TL_CHECK(map.xyz[i].allFinite(), "make_tiles: point " << i << " is not finite");
    lo = lo.cwiseMin(map.xyz[i]);
    hi = hi.cwiseMax(map.xyz[i]);
  }
  // Enough tiles per axis that the last one reaches the far side of the map.
  std::array<int, 3> count;
  for (int a = 0; a < 3; ++a) {
    const double extent = double(hi[a]) - lo[a];
    const double extra = std::ceil((extent - options.size) / options.stride);
    count[a] = 1 + static_cast<int>(std::max(0.0, extra));
    TL_CHECK(count[a] < 100000, "make_tiles: " << count[a] << " tiles along one axis; "
                                               "is the stride too small?");
  }
  auto corner = [&](int a, int i) { return lo[a] + float(i) * options.stride; };

  const std::size_t total = std::size_t(count[0]) * count[1] * count[2];
  std::vector<std::vector<std::uint32_t>> members(total);
  for (std::size_t p = 0; p < map.size(); ++p) {
    // Tiles i along axis a with corner(i) <= x <= corner(i) + size.
    std::array<int, 3> first, last;
    for (int a = 0; a < 3; ++a) {
      const float rel = map.xyz[p][a] - lo[a];
      int f = static_cast<int>(std::ceil((rel - options.size) / options.stride));
      int l = static_cast<int>(std::floor(rel / options.stride));
      f = std::clamp(f, 0, count[a] - 1);
      l = std::clamp(l, 0, count[a] - 1);
      // Guard against rounding at the boundaries: test membership exactly.
      while (f > 0 && map.xyz[p][a] - corner(a, f - 1) <= options.size) --f;
      while (f <= l && map.xyz[p][a] - corner(a, f) > options.size) ++f;
      while (l + 1 < count[a] && map.xyz[p][a] >= corner(a, l + 1)) ++l;
      while (l >= f && map.xyz[p][a] < corner(a, l)) --l;
      first[a] = f;
      last[a] = l;
    }
    for (int k = first[2]; k <= last[2]; ++k)
      for (int j = first[1]; j <= last[1]; ++j)
        for (int i = first[0]; i <= last[0]; ++i)
          members[(std::size_t(k) * count[1] + j) * count[0] + i].push_back(
              static_cast<std::uint32_t>(p));
  }

  std::vector<Tile> tiles;
  for (int k = 0; k < count[2]; ++k)
    for (int j = 0; j < count[1]; ++j)
      for (int i = 0; i < count[0]; ++i) {
        auto& m = members[(std::size_t(k) * count[1] + j) * count[0] + i];
        if (m.empty() || m.size() < options.min_points) continue;
        Tile t;
        t.min_corner = {corner(0, i), corner(1, j), corner(2, k)};
        t.size = options.size;
        t.indices = std::move(m);
        tiles.push_back(std::move(t));
      }
  return tiles;
}

std::vector<std::uint32_t> sample_tile_points(const Tile& tile, std::size_t n,
                                              std::uint64_t seed) {
  TL_CHECK(!tile.indices.empty(), "sample_tile_points: the tile has no points");
  std::mt19937_64 rng(seed);
  std::vector<std::uint32_t> pool = tile.indices;
  std::vector<std::uint32_t> out;
  out.reserve(n);
  if (pool.size() >= n) {
    // Partial Fisher-Yates: the first n entries become a uniform sample without replacement.
    for (std::size_t i = 0; i < n; ++i) {
      std::uniform_int_distribution<std::size_t> pick(i, pool.size() - 1);
      std::swap(pool[i], pool[pick(rng)]);
    }
    out.assign(pool.begin(), pool.begin() + static_cast<std::ptrdiff_t>(n));
    return out;
  }
  out = pool;
  std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
  while (out.size() < n) out.push_back(pool[pick(rng)]);
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

TileNormalisation tile_normalisation(const Tile& tile, NormalisedRange range) {
  TL_CHECK(tile.size > 0.f, "tile_normalisation: the tile has no size");
  if (range == NormalisedRange::zero_to_one) return {tile.min_corner, 1.f / tile.size};
  return {tile.centre(), 2.f / tile.size};
}

std::vector<Eigen::Vector3f> normalise_points(const PointCloud& map,
                                              const std::vector<std::uint32_t>& indices,
                                              const TileNormalisation& norm) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(indices.size());
  for (std::uint32_t i : indices) {
    TL_CHECK(i < map.size(), "normalise_points: index " << i << " out of range");
    out.push_back(norm.to_normalised(map.xyz[i]));
  }
  return out;
}

const Tile* find_tile(const std::vector<Tile>& tiles, const Eigen::Vector3f& min_corner) {
  for (const Tile& t : tiles)
    if ((t.min_corner - min_corner).norm() < 1e-3f) return &t;
  return nullptr;
}

}  // namespace trafficloc
