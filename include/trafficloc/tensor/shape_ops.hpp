#pragma once
// Autograd-aware views, axis permutations and concatenation.
#include <vector>

#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

Tensor reshape(const Tensor& x, Shape shape);
Tensor slice_rows(const Tensor& x, int64_t begin, int64_t end);  // along dimension 0

// A contiguous copy with the axes reordered: axis i of the result is axis dims[i] of x (dims is
// a permutation of 0..rank-1; negative entries count from the end). Backward permutes back.
Tensor permute(const Tensor& x, const std::vector<int>& dims);
// permute() swapping two axes of an N-d tensor.
Tensor transpose(const Tensor& x, int axis0, int axis1);
// Concatenation of xs along `axis` (negative counts from the end); every other dimension must
// agree. Inputs may be empty along the axis.
Tensor concat(const std::vector<Tensor>& xs, int axis);

}  // namespace trafficloc::tensor
