#pragma once
// The optimizer update kernel (nn::Adam drives it; schedules live on the host).
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

struct AdamHyper {
  float lr = 1e-3f, beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f, weight_decay = 0.f;
  bool decoupled = false;  // AdamW: decay applied to the weights, not added to the gradient
};

// One Adam step at step number t >= 1, in place on param and the moments m, v (same shape).
void adam_update(const Tensor& param, const Tensor& grad, const Tensor& m, const Tensor& v,
                 const AdamHyper& hyper, int64_t t);

}  // namespace trafficloc::tensor
