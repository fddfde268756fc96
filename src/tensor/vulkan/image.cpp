// Vulkan kernels for image ops.
#include <algorithm>
#include <bit>
#include <cstdlib>
#include <string>

#include "dispatch.hpp"
#include "host_fallback.hpp"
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
  run_1d<shaders::nn_im2col>(x, {rd(x), wr(cols)}, p, g.N * g.C * g.kh * g.kw * g.Wo, 64);
}

namespace {
// TRAFFICLOC_CONV2D=implicit|im2col picks the conv2d forward; by default GPUs run the implicit
// GEMM and CPU devices (lavapipe) expand im2col, where the implicit kernel's per-pixel gathers
// measured 4x slower than im2col + the texel-buffer GEMM (356 vs 92 ms for 3x3 64->64 at
// 144x256) although it saves the K x P matrix.
bool use_implicit_conv(const vk::Context& ctx) {
  if (const char* e = std::getenv("TRAFFICLOC_CONV2D"); e && *e) {
    const std::string v = e;
    TL_CHECK(v == "implicit" || v == "im2col", "TRAFFICLOC_CONV2D must be 'implicit' or 'im2col', got '" << v << "'");
    return v == "implicit";
  }
  return ctx.device().type != vk::DeviceType::Cpu;
}
}  // namespace

bool VulkanKernels::conv2d_implicit(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y,
                                    const ConvGeom& g) {
  if (!use_implicit_conv(context_of(x))) return false;
  // Push constants of shaders/nn/conv2d_implicit.comp: the GEMM fields, then the geometry.
  struct {
    int32_t M, N, K4, N4, lda4, ldb4, ldc, offA4, offB4, offC, offBias, strideA4, strideB4, strideC, strideBias;
    float alpha, beta;
    int32_t K, Cin, H, W, Wo, stride, pad, KH, KW;
  } p{};
  const int64_t Cout = w.dim(0), K = g.C * g.kh * g.kw, P = g.Ho * g.Wo;
  const Tensor& bias = b.defined() ? b : w;
  p.M = int32_t(u32(Cout));
  p.N = int32_t(u32(P));
  p.K4 = int32_t(u32((K + 3) / 4));
  p.N4 = int32_t(u32((P + 3) / 4));
  p.ldc = p.N;
  p.offA4 = int32_t(off(w));
  p.offB4 = int32_t(off(x));
  p.offC = int32_t(off(y));
  p.offBias = int32_t(off(bias));
  p.strideB4 = int32_t(u32(g.C * g.H * g.W));
  p.strideC = int32_t(u32(Cout * P));
  p.alpha = 1.f;
  p.K = int32_t(u32(K));
  p.Cin = int32_t(g.C);
  p.H = int32_t(g.H);
  p.W = int32_t(g.W);
  p.Wo = int32_t(g.Wo);
  p.stride = int32_t(g.stride);
  p.pad = int32_t(g.pad);
  p.KH = int32_t(g.kh);
  p.KW = int32_t(g.kw);
  // 8 lanes, 16 output channels x 8 pixels per invocation, K unrolled twice (as the GEMM).
  constexpr uint32_t lanes = 8, tm = 16, tn4 = 2, ku = 2;
  const uint32_t gx = u32((p.N4 + lanes * tn4 - 1) / (lanes * tn4)), gy = u32((Cout + tm - 1) / tm);
  dispatch<shaders::nn_conv2d_implicit>(x, {lanes, tm, tn4, ku, std::bit_cast<uint32_t>(g.act_scale), uint32_t(g.act),
                                            b.defined() ? 1u : 0u, 0u}, {rd(w), rd(x), wr(y), rd(bias)}, p,
                                        gx, gy, u32(g.N));
  return true;
}

void VulkanKernels::col2im(const Tensor& cols, const Tensor& x, const ConvGeom& g) {
  struct { GeomPush g; uint32_t c_off, x_off; } p{geom(g), off(cols), off(x)};
  run_1d<shaders::nn_col2im>(x, {rd(cols), wr(x)}, p, g.N * g.C * g.W, 64);
}

void VulkanKernels::depthwise_conv(const Tensor& x, const Tensor& w, const Tensor& b,
                                   const Tensor& y, const ConvGeom& g) {
  const Tensor& bias = b.defined() ? b : w;
  struct { GeomPush g; uint32_t x_off, w_off, b_off, y_off, has_bias; } p{
      geom(g), off(x), off(w), off(bias), off(y), b.defined() ? 1u : 0u};
  // Output columns per invocation. On CPU devices two neighbouring columns share their input
  // window (lavapipe, depthwise 3x3 at 144x256x96: 20.3 ms with one column and no row reuse,
  // 10.1 ms with row reuse, 9.1 ms with two columns; 4, 8 and 16 columns were no faster on the
  // whole encoder). GPUs keep one column per invocation, the most parallelism (not measured).
  const int64_t columns = context_of(x).device().type == vk::DeviceType::Cpu ? 2 : 1;
  const int64_t n = g.N * g.C * ((g.Wo + columns - 1) / columns);
  const int64_t groups = (n + 63) / 64;
  const uint32_t gx = static_cast<uint32_t>(std::min<int64_t>(groups, 65535));
  // Kernel size, stride, columns and activation are specialization constants (taps and window in
  // registers, one activation compiled in).
  dispatch<shaders::nn_depthwise_conv>(x,
                                       {u32(g.kh), u32(g.kw), u32(g.stride), u32(columns), uint32_t(g.act),
                                        std::bit_cast<uint32_t>(g.act_scale)},
                                       {rd(x), rd(w), rd(bias), wr(y)}, p, gx, u32((groups + gx - 1) / gx), 1);
}

void VulkanKernels::depthwise_conv_backward(const Tensor& x, const Tensor& w, const Tensor& gy,
                                            const Tensor& gx, const Tensor& gw,
                                            const ConvGeom& g) {
  if (!binds(x, 5)) return on_host(&detail::Kernels::depthwise_conv_backward, x, x, w, gy, gx, gw, g);
  struct { GeomPush g; uint32_t x_off, w_off, gy_off, gx_off, gw_off; } p{
      geom(g), off(x), off(w), off(gy), off(gx), off(gw)};
  // Mode 0: the input gradient per input pixel; mode 1: the weight gradient.
  run_1d<shaders::nn_depthwise_conv_backward>(x, {rd(x), rd(w), rd(gy), wr(gx), wr(gw)}, p,
                                              g.N * g.C * g.H * g.W, 64, {0u});
  run_1d<shaders::nn_depthwise_conv_backward>(x, {rd(x), rd(w), rd(gy), wr(gx), wr(gw)}, p,
                                              g.C * g.kh * g.kw, 64, {1u});
}

void VulkanKernels::max_pool2x2(const Tensor& x, const Tensor& y, const Tensor& idx, int64_t P,
                                int64_t H, int64_t W) {
  struct { uint32_t planes, H, W, x_off, y_off, i_off; } p{u32(P), u32(H), u32(W), off(x), off(y), off(idx)};
  run_1d<shaders::nn_max_pool2x2>(x, {rd(x), wr(y), wr(idx)}, p, P * (H / 2) * (W / 2), 256);
}

void VulkanKernels::max_pool2x2_backward(const Tensor& gy, const Tensor& idx, const Tensor& gx,
                                         int64_t P, int64_t H, int64_t W) {
  struct { uint32_t planes, H, W, gy_off, i_off, gx_off; } p{u32(P), u32(H), u32(W), off(gy), off(idx), off(gx)};
  run_1d<shaders::nn_max_pool2x2_backward>(gy, {rd(gy), rd(idx), wr(gx)}, p, P * H * W, 256);
}

void VulkanKernels::upsample2x(const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W,
                               bool half_pixel) {
  struct { uint32_t planes, H, W, x_off, y_off, half_pixel; } p{u32(P), u32(H), u32(W), off(x), off(y), half_pixel};
  run_1d<shaders::nn_upsample2x>(x, {rd(x), wr(y)}, p, P * 4 * H * W, 256);
}

void VulkanKernels::upsample2x_backward(const Tensor& gy, const Tensor& gx, int64_t P, int64_t H,
                                        int64_t W, bool half_pixel) {
  struct { uint32_t planes, H, W, gy_off, gx_off, half_pixel; } p{u32(P), u32(H), u32(W), off(gy), off(gx), half_pixel};
  run_1d<shaders::nn_upsample2x_backward>(gy, {rd(gy), wr(gx)}, p, P * H * W, 256);
}

void VulkanKernels::pad2d(const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W,
                          int64_t Ho, int64_t Wo, int64_t top, int64_t left) {
  TL_CHECK(std::abs(top) < (int64_t(1) << 31) && std::abs(left) < (int64_t(1) << 31), "pad2d: offset too large");
  struct { uint32_t planes, H, W, Ho, Wo; int32_t top, left; uint32_t x_off, y_off; } p{
      u32(P), u32(H), u32(W), u32(Ho), u32(Wo), int32_t(top), int32_t(left), off(x), off(y)};
  run_1d<shaders::nn_pad2d>(x, {rd(x), wr(y)}, p, P * Ho * Wo, 256);
}

}  // namespace trafficloc::tensor::vulkan
