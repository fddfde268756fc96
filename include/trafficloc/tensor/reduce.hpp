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

}  // namespace trafficloc::tensor
