#pragma once
// Exact farthest point sampling: starting from one point, repeatedly take the point farthest
// from all points taken so far (ties: the lowest index). O(N * M) with a running array of
// squared distances to the nearest selected point.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace trafficloc {

// Indices of m points, in selection order (so the first k of an FPS of m are an FPS of k).
// Throws trafficloc::Error when m is 0 or larger than the number of points, or when `start`
// is out of range.
std::vector<std::uint32_t> farthest_point_sampling_from(const std::vector<Eigen::Vector3f>& points,
                                                        std::size_t m, std::uint32_t start);

// The start point is drawn uniformly from the seed.
std::vector<std::uint32_t> farthest_point_sampling(const std::vector<Eigen::Vector3f>& points,
                                                   std::size_t m, std::uint64_t seed);

// PCL's pcl::FarthestPointSampling filter on the same points (the baseline of the benchmark).
std::vector<std::uint32_t> farthest_point_sampling_pcl(const std::vector<Eigen::Vector3f>& points,
                                                       std::size_t m, unsigned seed);

}  // namespace trafficloc
