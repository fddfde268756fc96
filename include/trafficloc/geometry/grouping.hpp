#pragma once
// Point groups around sampled centres: every point joins its nearest centre (the paper's
// point groups G_1..G_M), and each centre's k nearest centres (the Point Transformer's
// neighbourhoods). Both use a kd-tree over the centres.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace trafficloc {

struct PointGroups {
  std::vector<std::uint32_t> group_of_point;            // size N: index of the nearest centre
  std::vector<std::vector<std::uint32_t>> members;      // size M: points of each group, ascending
};

// Throws trafficloc::Error when there are no centres or a coordinate is not finite.
PointGroups group_by_nearest_centre(const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<Eigen::Vector3f>& centres);

// Row-major M x k: for each centre its k nearest centres by increasing distance, itself
// first. Throws trafficloc::Error when k is 0 or exceeds the number of centres.
std::vector<std::uint32_t> knn_of_centres(const std::vector<Eigen::Vector3f>& centres,
                                          std::size_t k = 16);

// points[indices[i]] for every i.
std::vector<Eigen::Vector3f> gather_points(const std::vector<Eigen::Vector3f>& points,
                                           const std::vector<std::uint32_t>& indices);

}  // namespace trafficloc
