#pragma once
// Input checks shared by the pose solvers.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc::detail {

// Throws trafficloc::Error for size mismatch, non-finite values or invalid K.
void check_matches(const std::vector<Eigen::Vector2d>& pixels,
                   const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                   const char* who);

// Why the points (or the subset) cannot fix a pose: coincident or collinear. Empty when fine.
std::string degeneracy(const std::vector<Eigen::Vector3d>& points,
                       const std::vector<std::uint32_t>* subset);

}  // namespace trafficloc::detail
