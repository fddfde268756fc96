#pragma once
// Autograd-aware views.
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

Tensor reshape(const Tensor& x, Shape shape);
Tensor slice_rows(const Tensor& x, int64_t begin, int64_t end);  // along dimension 0

}  // namespace trafficloc::tensor
