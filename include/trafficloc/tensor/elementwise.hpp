#pragma once
// Elementwise ops with backward. add/sub/mul/div broadcast b over leading dimensions: b's shape
// must equal a trailing part of a's shape (or all of it).
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

Tensor add(const Tensor& a, const Tensor& b);
Tensor sub(const Tensor& a, const Tensor& b);
Tensor mul(const Tensor& a, const Tensor& b);
Tensor div(const Tensor& a, const Tensor& b);  // IEEE: x / 0 is +-inf or nan
Tensor scale(const Tensor& x, float factor);
Tensor relu(const Tensor& x);
Tensor leaky_relu(const Tensor& x, float negative_slope = 0.01f);
Tensor gelu(const Tensor& x);  // tanh approximation, the same formula as the GEMM epilogue
Tensor sigmoid(const Tensor& x);
Tensor hard_swish(const Tensor& x);    // x * relu6(x + 3) / 6
Tensor hard_sigmoid(const Tensor& x);  // relu6(x + 3) / 6
Tensor exp(const Tensor& x);
Tensor log(const Tensor& x);  // natural logarithm; nan below 0, -inf at 0
// x stored as `dtype`, converted where it lives (f32 <-> f64 on the CPU backend, f16 <-> f32
// on Vulkan); x itself when it already is. The gradient converts back.
Tensor cast(const Tensor& x, DType dtype);

}  // namespace trafficloc::tensor
