// Vulkan kernels for image ops.
#include <algorithm>

#include "dispatch.hpp"
#include "vulkan_kernels.hpp"

namespace trafficloc::tensor::vulkan {

namespace {
struct GeomPush {
  uint32_t N, C, H, W, kh, kw, stride, pad, Ho, Wo;
};
GeomPush geom(const detail::Kernels::ConvGeom& g) {
  return {u32(g.N), u32(g.C), u32(g.H), u32(g.W), u32(g.kh), u32(g.kw), u32(g.stride), u32(g.pad), u32(g.Ho), u32(g.Wo)};
}
}  // namespace

void VulkanKernels::im2col(const Tensor& x, const Tensor& cols, const ConvGeom& g) {
  struct { GeomPush g; uint32_t x_off, c_off; } p{geom(g), off(x), off(cols)};
  run_1d(x, "nn/im2col", {rd(x), wr(cols)}, p, g.N * g.C * g.kh * g.kw * g.Wo, 64);
}

void VulkanKernels::col2im(const Tensor& cols, const Tensor& x, const ConvGeom& g) {
  struct { GeomPush g; uint32_t c_off, x_off; } p{geom(g), off(cols), off(x)};
  run_1d(x, "nn/col2im", {rd(cols), wr(x)}, p, g.N * g.C * g.W, 64);
}

void VulkanKernels::depthwise_conv(const Tensor& x, const Tensor& w, const Tensor& b,
                                   const Tensor& y, const ConvGeom& g) {
  const Tensor& bias = b.defined() ? b : w;
  struct { GeomPush g; uint32_t x_off, w_off, b_off, y_off, has_bias; } p{
      geom(g), off(x), off(w), off(bias), off(y), b.defined() ? 1u : 0u};
  const int64_t n = g.N * g.C * g.Wo;
  const int64_t groups = (n + 63) / 64;
  const uint32_t gx = static_cast<uint32_t>(std::min<int64_t>(groups, 65535));
  // The kernel size is a specialization constant (taps in registers).
  context_of(x).dispatch(vk::Kernel{"nn/depthwise_conv", {u32(g.kh), u32(g.kw)}}, {rd(x), rd(w), rd(bias), wr(y)}, p,
                         gx, u32((groups + gx - 1) / gx), 1);
}

void VulkanKernels::depthwise_conv_backward(const Tensor& x, const Tensor& w, const Tensor& gy,
                                            const Tensor& gx, const Tensor& gw,
                                            const ConvGeom& g) {
  struct { GeomPush g; uint32_t x_off, w_off, gy_off, gx_off, gw_off, mode; } p{
      geom(g), off(x), off(w), off(gy), off(gx), off(gw), 0u};
  run_1d(x, "nn/depthwise_conv_backward", {rd(x), rd(w), rd(gy), wr(gx), wr(gw)}, p, g.N * g.C * g.H * g.W, 64);
  p.mode = 1u;
  run_1d(x, "nn/depthwise_conv_backward", {rd(x), rd(w), rd(gy), wr(gx), wr(gw)}, p, g.C * g.kh * g.kw, 64);
}

void VulkanKernels::max_pool2x2(const Tensor& x, const Tensor& y, const Tensor& idx, int64_t P,
                                int64_t H, int64_t W) {
  struct { uint32_t planes, H, W, x_off, y_off, i_off; } p{u32(P), u32(H), u32(W), off(x), off(y), off(idx)};
  run_1d(x, "nn/max_pool2x2", {rd(x), wr(y), wr(idx)}, p, P * (H / 2) * (W / 2), 256);
}

void VulkanKernels::max_pool2x2_backward(const Tensor& gy, const Tensor& idx, const Tensor& gx,
                                         int64_t P, int64_t H, int64_t W) {
  struct { uint32_t planes, H, W, gy_off, i_off, gx_off; } p{u32(P), u32(H), u32(W), off(gy), off(idx), off(gx)};
  run_1d(gy, "nn/max_pool2x2_backward", {rd(gy), rd(idx), wr(gx)}, p, P * H * W, 256);
}

void VulkanKernels::upsample2x(const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W) {
  struct { uint32_t planes, H, W, x_off, y_off; } p{u32(P), u32(H), u32(W), off(x), off(y)};
  run_1d(x, "nn/upsample2x", {rd(x), wr(y)}, p, P * 4 * H * W, 256);
}

void VulkanKernels::upsample2x_backward(const Tensor& gy, const Tensor& gx, int64_t P, int64_t H,
                                        int64_t W) {
  struct { uint32_t planes, H, W, gy_off, gx_off; } p{u32(P), u32(H), u32(W), off(gy), off(gx)};
  run_1d(gy, "nn/upsample2x_backward", {rd(gy), wr(gx)}, p, P * H * W, 256);
}

}  // namespace trafficloc::tensor::vulkan
