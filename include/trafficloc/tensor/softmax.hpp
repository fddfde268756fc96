#pragma once
// Softmax and log-softmax over the last axis.
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

Tensor softmax(const Tensor& x);
Tensor log_softmax(const Tensor& x);

}  // namespace trafficloc::tensor
