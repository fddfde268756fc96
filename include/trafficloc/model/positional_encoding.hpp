#pragma once
// Sinusoidal positional encodings added before the fusion (paper Sec. 4.2): 2-D for the image
// patches (column, row of the coarse grid), 3-D for the group centres (normalised tile frame).
#include <Eigen/Core>
#include <vector>

namespace trafficloc::model {

// rows x cols patches -> (rows * cols) x dim values, row-major, patch index = row * cols + col.
std::vector<float> patch_positional_encoding(int cols, int rows, int dim);
// Centres in the normalised tile frame ([-1, 1]^3) -> centres.size() x dim values.
std::vector<float> point_positional_encoding(const std::vector<Eigen::Vector3f>& centres, int dim);

}  // namespace trafficloc::model
