#pragma once
// Normalisations: LayerNorm over the last axis with affine gamma/beta, and L2 normalisation
// along any axis (x / max(|x|, eps)).
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

Tensor layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, float eps = 1e-5f);
Tensor l2_normalize(const Tensor& x, int axis, float eps = 1e-12f);

}  // namespace trafficloc::tensor
