#pragma once
// The grid of coarse image patches at stride s (the encoder's 1/16 feature map): patch (col,
// row) covers pixels [s col, s col + s) x [s row, s row + s); its centre pixel is
// s col + (s - 1) / 2 in the convention where (0,0) is the centre of the top-left pixel.
#include <Eigen/Core>
#include <cmath>

namespace trafficloc {

struct PatchGrid {
  int stride = 16;
  int cols = 0, rows = 0;

  static PatchGrid for_image(int width, int height, int stride = 16) {
    return {stride, (width + stride - 1) / stride, (height + stride - 1) / stride};
  }
  int count() const { return cols * rows; }
  int index(int col, int row) const { return row * cols + col; }
  Eigen::Vector2d centre_pixel(int col, int row) const {
    return {stride * col + 0.5 * (stride - 1), stride * row + 0.5 * (stride - 1)};
  }
  Eigen::Vector2d centre_pixel(int index) const { return centre_pixel(index % cols, index / cols); }
  // The patch holding pixel (u, v); may be outside the grid for pixels outside the image.
  Eigen::Vector2i patch_of(const Eigen::Vector2d& pixel) const {
    return {static_cast<int>(std::floor((pixel.x() + 0.5) / stride)),
            static_cast<int>(std::floor((pixel.y() + 0.5) / stride))};
  }
  bool contains(const Eigen::Vector2i& patch) const {
    return patch.x() >= 0 && patch.x() < cols && patch.y() >= 0 && patch.y() < rows;
  }
};

}  // namespace trafficloc
