#include "trafficloc/geometry/ground_height.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

GroundHeight::GroundHeight(const PointCloud& map, double cell, double percentile) : cell_(cell) {
  TL_CHECK(cell > 0 && std::isfinite(cell), "GroundHeight: the cell size must be positive, got " << cell);
  TL_CHECK(percentile >= 0 && percentile <= 1, "GroundHeight: the percentile must be in [0, 1], got " << percentile);
  if (map.empty()) return;
  Eigen::Vector2f lo(std::numeric_limits<float>::max(), std::numeric_limits<float>::max()), hi = -lo;
  for (const Eigen::Vector3f& p : map.xyz) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
  origin_ = lo.cast<double>();
  cols_ = int(std::floor((hi.x() - lo.x()) / cell)) + 1;
  rows_ = int(std::floor((hi.y() - lo.y()) / cell)) + 1;
  std::vector<std::vector<float>> cells(std::size_t(cols_) * rows_);
  for (const Eigen::Vector3f& p : map.xyz) {
    const int c = std::min(cols_ - 1, int((p.x() - lo.x()) / cell));
    const int r = std::min(rows_ - 1, int((p.y() - lo.y()) / cell));
    cells[std::size_t(r) * cols_ + c].push_back(p.z());
  }
  z_.assign(cells.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    std::vector<float>& v = cells[i];
    if (v.empty()) continue;
    const auto k = std::ptrdiff_t(std::lround(percentile * double(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    z_[i] = v[std::size_t(k)];
  }
}

GroundHeight::GroundHeight(double cell, const Eigen::Vector2d& origin, int cols, int rows, std::vector<float> z)
    : cell_(cell), origin_(origin), cols_(cols), rows_(rows), z_(std::move(z)) {
  TL_CHECK(cell > 0 && std::isfinite(cell), "ground grid: the cell size must be positive, got " << cell);
  TL_CHECK(origin.allFinite(), "ground grid: the origin is not finite");
  TL_CHECK(cols >= 0 && rows >= 0 && (cols == 0) == (rows == 0) && std::size_t(cols) * std::size_t(rows) == z_.size(),
           "ground grid: " << rows << " x " << cols << " cells but " << z_.size() << " values");
  for (float v : z_) TL_CHECK(std::isnan(v) || std::isfinite(v), "ground grid: an infinite height");
}

std::optional<double> GroundHeight::at(double x, double y, double radius) const {
  if (empty() || !std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  const int reach = int(std::ceil(radius / cell_));
  const int c0 = int(std::floor((x - origin_.x()) / cell_)), r0 = int(std::floor((y - origin_.y()) / cell_));
  std::optional<double> lowest;
  for (int r = std::max(0, r0 - reach); r <= std::min(rows_ - 1, r0 + reach); ++r)
    for (int c = std::max(0, c0 - reach); c <= std::min(cols_ - 1, c0 + reach); ++c) {
      const float z = z_[std::size_t(r) * cols_ + c];
      if (std::isnan(z)) continue;
      // Distance from (x, y) to the cell's nearest point.
      const double dx = std::max({0.0, origin_.x() + c * cell_ - x, x - (origin_.x() + (c + 1) * cell_)});
      const double dy = std::max({0.0, origin_.y() + r * cell_ - y, y - (origin_.y() + (r + 1) * cell_)});
      if (dx * dx + dy * dy > radius * radius) continue;
      if (!lowest || z < *lowest) lowest = z;
    }
  return lowest;
}

}  // namespace trafficloc
