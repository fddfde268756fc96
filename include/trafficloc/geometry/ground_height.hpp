#pragma once
// The height of a map's ground under any xy position: a grid of cells, each holding a low
// percentile of the z of the map points that fall in it (the road and pavement, not a car roof
// or an overhanging sign). Used to tell how high above the ground a camera hangs.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "trafficloc/geometry/point_cloud.hpp"

namespace trafficloc {

class GroundHeight {
 public:
  GroundHeight() = default;
  // cell: grid cell size (m); percentile in [0, 1] of each cell's z values.
  explicit GroundHeight(const PointCloud& map, double cell = 2.0, double percentile = 0.05);

  // The ground z under (x, y): the lowest cell value within `radius` metres, or nullopt when no
  // map point lies that close (outside the map).
  std::optional<double> at(double x, double y, double radius = 6.0) const;
  bool empty() const { return cols_ == 0; }

  // The grid itself (prepared map files store it): cell size, the xy of cell (0, 0)'s corner,
  // and rows x cols values, row-major. Throws trafficloc::Error for an inconsistent grid.
  GroundHeight(double cell, const Eigen::Vector2d& origin, int cols, int rows, std::vector<float> z);
  double cell() const { return cell_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  const std::vector<float>& values() const { return z_; }

 private:
  double cell_ = 2.0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  int cols_ = 0, rows_ = 0;
  std::vector<float> z_;  // per cell, NaN where the cell holds no point
};

}  // namespace trafficloc
