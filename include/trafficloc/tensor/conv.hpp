#pragma once
// Image ops on NCHW tensors, with backward.
#include <vector>

#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

// x (N,Cin,H,W), weight (Cout,Cin,kh,kw), bias (Cout) or undefined; dilation 1.
// Lowered to im2col + the backend's GEMM.
Tensor conv2d(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride = 1,
              int padding = 0);
// x (N,C,H,W), weight (C,1,kh,kw), bias (C) or undefined.
Tensor depthwise_conv2d(const Tensor& x, const Tensor& weight, const Tensor& bias,
                        int stride = 1, int padding = 0);
// 2x2 max-pool, stride 2 (odd trailing rows/columns are dropped).
Tensor max_pool2x2(const Tensor& x);
// (N,C,H,W) -> (N,C)
Tensor global_avg_pool(const Tensor& x);
// Bilinear x2, half-pixel centres (align_corners = false), edges clamped.
Tensor upsample_bilinear2x(const Tensor& x);
// Concatenation along dimension 1 (channels); the other dimensions must agree.
Tensor concat_channels(const std::vector<Tensor>& xs);

}  // namespace trafficloc::tensor
