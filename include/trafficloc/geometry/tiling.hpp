#pragma once
// Tiles of a map: axis-aligned cubes of side `size` placed every `stride` metres from the map's
// minimum corner, so that together they cover every point (tiles overlap when stride < size).
// Tiles with fewer than `min_points` points are dropped. Then sampling of a fixed number of
// points per tile and normalisation of a tile to the unit cube.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/point_cloud.hpp"

namespace trafficloc {

struct TilingOptions {
  float size = 50.f;              // cube side (m)
  float stride = 25.f;            // distance between neighbouring tiles' corners (m)
  std::size_t min_points = 1024;  // tiles with fewer points are dropped
};

struct Tile {
  Eigen::Vector3f min_corner = Eigen::Vector3f::Zero();
  float size = 0.f;
  std::vector<std::uint32_t> indices;  // points of the map inside the closed cube, ascending

  Eigen::Vector3f centre() const { return min_corner + Eigen::Vector3f::Constant(0.5f * size); }
  bool contains(const Eigen::Vector3f& p) const {
    return ((p - min_corner).array() >= 0.f).all() && ((p - min_corner).array() <= size).all();
  }
};

// Throws trafficloc::Error for an empty map, non-finite points, or size/stride that are not
// positive (stride larger than size would leave gaps and is rejected too). Tiles are ordered
// by their corner, x fastest, then y, then z.
std::vector<Tile> make_tiles(const PointCloud& map, const TilingOptions& options = {});

// The tile whose min corner is `min_corner` (within 1 mm), as a dataset's tile record names
// it; nullptr when there is none.
const Tile* find_tile(const std::vector<Tile>& tiles, const Eigen::Vector3f& min_corner);
// Points per tile fed to the network (paper: N = 20480).
inline constexpr std::size_t kTilePoints = 20480;

// Exactly n indices into the map taken from the tile: without replacement when the tile has at
// least n points, otherwise every point once plus random repeats. Same seed, same result.
// Typical call: sample_tile_points(tile, kTilePoints, seed).
std::vector<std::uint32_t> sample_tile_points(const Tile& tile, std::size_t n,
                                              std::uint64_t seed);

// A similarity that maps a tile onto a normalised cube: p_normalised = (p - offset) * scale.
struct TileNormalisation {
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();
  float scale = 1.f;

  Eigen::Vector3f to_normalised(const Eigen::Vector3f& p) const { return (p - offset) * scale; }
  Eigen::Vector3f to_world(const Eigen::Vector3f& q) const { return q / scale + offset; }
};

enum class NormalisedRange {
  zero_to_one,       // [0, 1]^3: the tile's min corner goes to 0
  minus_one_to_one,  // [-1, 1]^3: the tile's centre goes to 0 (the authors' code)
};

TileNormalisation tile_normalisation(const Tile& tile,
                                     NormalisedRange range = NormalisedRange::minus_one_to_one);

// The points `indices` of `map`, normalised with `norm`.
std::vector<Eigen::Vector3f> normalise_points(const PointCloud& map,
                                              const std::vector<std::uint32_t>& indices,
                                              const TileNormalisation& norm);

}  // namespace trafficloc
