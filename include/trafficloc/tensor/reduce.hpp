#pragma once
// Reductions over one axis (the axis is removed from the shape).
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

Tensor sum(const Tensor& x, int axis);
Tensor mean(const Tensor& x, int axis);

struct MaxResult {
  Tensor values;
  Tensor indices;  // I32, position of the maximum along the axis (first one on ties)
};
MaxResult max(const Tensor& x, int axis);

// Reductions over `axis` of the elements whose mask is nonzero. mask is i32 (0 = left out) of
// x's shape, or of x's leading dimensions up to and including `axis` and then the same for
// every position after it (a (B, L) token mask for (B, L, C) features reduced over L). A row
// with no element kept gives 0 for all three (masked_max's index is then -1) and passes no
// gradient; the mask gets none.
Tensor masked_sum(const Tensor& x, const Tensor& mask, int axis);
Tensor masked_mean(const Tensor& x, const Tensor& mask, int axis);
MaxResult masked_max(const Tensor& x, const Tensor& mask, int axis);

}  // namespace trafficloc::tensor
