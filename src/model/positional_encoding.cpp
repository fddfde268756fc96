#include "trafficloc/model/positional_encoding.hpp"

#include <cmath>

namespace trafficloc::model {

std::vector<float> patch_positional_encoding(int cols, int rows, int dim) {
  // dim / 4 frequencies, each giving sin and cos of the column and of the row.
  const int nf = dim / 4;
  std::vector<float> pe(static_cast<std::size_t>(cols) * rows * dim, 0.f);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      float* out = &pe[(static_cast<std::size_t>(r) * cols + c) * dim];
      for (int i = 0; i < nf; ++i) {
        const float w = std::pow(1000.f, -float(i) / float(nf));
        out[4 * i + 0] = std::sin(c * w);
        out[4 * i + 1] = std::cos(c * w);
        out[4 * i + 2] = std::sin(r * w);
        out[4 * i + 3] = std::cos(r * w);
      }
    }
  return pe;
}

std::vector<float> point_positional_encoding(const std::vector<Eigen::Vector3f>& centres, int dim) {
  // dim / 6 frequencies per axis from pi to 64 pi (a tile side spans 2 units); the rest is 0.
  const int nf = dim / 6;
  std::vector<float> pe(centres.size() * dim, 0.f);
  for (std::size_t m = 0; m < centres.size(); ++m) {
    float* out = &pe[m * dim];
    for (int i = 0; i < nf; ++i) {
      const float w = float(M_PI) * std::pow(2.f, 6.f * float(i) / float(std::max(nf - 1, 1)));
      for (int a = 0; a < 3; ++a) {
        out[6 * i + 2 * a] = std::sin(centres[m][a] * w);
        out[6 * i + 2 * a + 1] = std::cos(centres[m][a] * w);
      }
    }
  }
  return pe;
}

}  // namespace trafficloc::model
