#include "match_checks.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "trafficloc/core/error.hpp"

namespace trafficloc::detail {

void check_matches(const std::vector<Eigen::Vector2d>& pixels,
                   const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                   const char* who) {
  TL_CHECK(pixels.size() == points.size(),
           who << ": " << pixels.size() << " pixels for " << points.size() << " points");
  TL_CHECK(K.valid() && std::isfinite(K.fx) && std::isfinite(K.fy) && std::isfinite(K.cx) &&
               std::isfinite(K.cy),
           who << ": invalid intrinsics (fx " << K.fx << ", fy " << K.fy << ", " << K.width
               << "x" << K.height << ")");
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    TL_CHECK(pixels[i].allFinite(), who << ": pixel of match " << i << " is not finite");
    TL_CHECK(points[i].allFinite(), who << ": 3D point of match " << i << " is not finite");
  }
}

std::string degeneracy(const std::vector<Eigen::Vector3d>& points,
                       const std::vector<std::uint32_t>* subset) {
  const std::size_t n = subset ? subset->size() : points.size();
  if (n == 0) return "no points";
  auto at = [&](std::size_t k) -> const Eigen::Vector3d& {
    return subset ? points[(*subset)[k]] : points[k];
  };
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < n; ++k) mean += at(k);
  mean /= double(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d d = at(k) - mean;
    cov += d * d.transpose();
  }
  cov /= double(n);
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues();
  const double largest = ev[2], middle = ev[1];
  if (!(largest > 1e-18)) return "all 3D points coincide";
  // Spread across the line relative to along it: below 1e-6 the points are a line.
  if (std::sqrt(std::max(middle, 0.0) / largest) < 1e-6) return "the 3D points are collinear";
  return {};
}

}  // namespace trafficloc::detail
