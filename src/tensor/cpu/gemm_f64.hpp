#pragma once
// fp64 GEMM on the CPU (Eigen) for the finite-difference reference path; same contract as
// Backend::gemm.
#include "trafficloc/core/gemm.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor::cpu {

void gemm_f64(const GemmDesc& desc, const Tensor& a, const Tensor& b, const Tensor& c,
              const Tensor& bias);

}  // namespace trafficloc::tensor::cpu
