#pragma once
// The point branch's grouping of one sampled tile in one call: M farthest-point centres, every
// point's nearest centre, and each centre's k nearest centres (paper Sec. 4.1: M = 512 groups,
// k = 16 for the Point Transformer).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/grouping.hpp"

namespace trafficloc {

struct TileGroups {
  std::vector<std::uint32_t> centre_indices;  // M indices into the points, in FPS order
  std::vector<Eigen::Vector3f> centres;       // the centres' coordinates
  PointGroups groups;                         // nearest-centre assignment of every point
  std::size_t k = 0;
  std::vector<std::uint32_t> centre_knn;      // M x k, row-major, each row starting with itself
};

// Throws trafficloc::Error for invalid M or k (see fps.hpp, grouping.hpp).
TileGroups make_tile_groups(const std::vector<Eigen::Vector3f>& points, std::size_t centres,
                            std::size_t k, std::uint64_t seed);

}  // namespace trafficloc
