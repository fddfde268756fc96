#pragma once
// Matrix products through the backend's GEMM kernel.
#include "trafficloc/core/gemm.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

// op(a) @ op(b). a is (M,K) or (batch,M,K); b is (K,N) or (batch,K,N), a 2-D b is shared by all
// batches. With trans_a / trans_b the stored operand is the transpose (K,M) / (N,K).
Tensor matmul(const Tensor& a, const Tensor& b, bool trans_a = false, bool trans_b = false);

// act(x (..., in) @ weight(out, in)^T + bias(out)). bias may be undefined. The activation runs
// in the GEMM's epilogue when autograd does not record the op (inference), as an op of its own
// otherwise; the results are the same.
Tensor linear(const Tensor& x, const Tensor& weight, const Tensor& bias = {}, Activation act = Activation::None);

}  // namespace trafficloc::tensor
