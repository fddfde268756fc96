#pragma once
// Image ops on NCHW tensors, with backward.
#include <vector>

#include "trafficloc/core/gemm.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

// Zero padding of a convolution's input: `size` rows and columns on every side, and
// `extra_bottom` rows / `extra_right` columns more after the input (TF's asymmetric 'SAME'
// padding without a padded copy of the input).
struct ConvPadding {
  int size = 0, extra_bottom = 0, extra_right = 0;
  ConvPadding(int p = 0) : size(p) {}  // NOLINT: conv2d(x, w, b, 1, 1) pads 1 on every side
  ConvPadding(int p, int bottom, int right) : size(p), extra_bottom(bottom), extra_right(right) {}
};

// x (N,Cin,H,W), weight (Cout,Cin,kh,kw), bias (Cout) or undefined; dilation 1.
// Lowered to im2col + the backend's GEMM. `act` is applied to the output and then multiplied
// by `act_scale`: inside the GEMM's epilogue when autograd does not record the op (inference, a
// frozen backbone), as ops of their own otherwise; the results are the same.
Tensor conv2d(const Tensor& x, const Tensor& weight, const Tensor& bias, int stride = 1,
              ConvPadding padding = 0, Activation act = Activation::None, float act_scale = 1.f);
// x (N,C,H,W), weight (C,1,kh,kw), bias (C) or undefined; `act` (None, ReLU or HardSwish) and
// `act_scale` as for conv2d, inside the kernel when not recorded.
Tensor depthwise_conv2d(const Tensor& x, const Tensor& weight, const Tensor& bias,
                        int stride = 1, ConvPadding padding = 0, Activation act = Activation::None,
                        float act_scale = 1.f);
// 2x2 max-pool, stride 2 (odd trailing rows/columns are dropped).
Tensor max_pool2x2(const Tensor& x);
// (N,C,H,W) -> (N,C)
Tensor global_avg_pool(const Tensor& x);
// Bilinear x2, half-pixel centres (align_corners = false), edges clamped.
Tensor upsample_bilinear2x(const Tensor& x);
// Bilinear x2 sampling the input at o / 2 (TF's legacy ResizeBilinear: align_corners = false,
// half_pixel_centers = false), edges clamped.
Tensor upsample_bilinear2x_asymmetric(const Tensor& x);
// Zero padding of the last two dimensions (N,C,H,W) -> (N,C,top+H+bottom,left+W+right), e.g.
// TF's asymmetric 'SAME' padding before a convolution.
Tensor pad2d(const Tensor& x, int top, int bottom, int left, int right);
// Concatenation along dimension 1 (channels); the other dimensions must agree.
Tensor concat_channels(const std::vector<Tensor>& xs);

}  // namespace trafficloc::tensor
