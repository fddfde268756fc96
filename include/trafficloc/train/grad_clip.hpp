#pragma once
// Global gradient-norm clipping before the optimizer step (the authors' code clips at 0.5).
// The norm and the scaling run as tensor ops on the parameters' backend; one scalar (the total
// squared norm) comes to the host per call.
#include <vector>

#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::train {

// The L2 norm of all gradients of `parameters` taken together (parameters without a gradient
// count as zero): fp32 sums of squares on the device, one scalar downloaded.
double grad_norm(const std::vector<tensor::Tensor>& parameters);

struct ClipResult {
  double norm = 0;       // the global norm before clipping
  bool clipped = false;  // the gradients were scaled
};

// When the global norm exceeds max_norm (> 0), replaces every gradient g by
// g * max_norm / (norm + 1e-6) (the rule of torch.nn.utils.clip_grad_norm_); otherwise the
// gradients are left untouched, bit for bit.
ClipResult clip_grad_norm(const std::vector<tensor::Tensor>& parameters, double max_norm);

// Multiplies every gradient of `parameters` by `factor` (the mean of accumulated gradients).
void scale_gradients(const std::vector<tensor::Tensor>& parameters, double factor);

}  // namespace trafficloc::train
