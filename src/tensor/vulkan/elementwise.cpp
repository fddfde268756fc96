// Vulkan kernels: fill, copies, unary and binary elementwise ops, Adam.
#include <cstring>

#include "dispatch.hpp"
#include "vulkan_kernels.hpp"

namespace trafficloc::tensor::vulkan {

void VulkanKernels::fill(const Tensor& y, double value) {
  uint32_t bits;
  if (y.dtype() == DType::I32) {
    const int32_t v = static_cast<int32_t>(value);
    std::memcpy(&bits, &v, 4);
  } else {
    bits = vk::float_bits(static_cast<float>(value));
  }
  context_of(y).fill(y.slice(), y.bytes(), bits);
}

void VulkanKernels::copy2d(const Tensor& src, int64_t src_ld, const Tensor& dst, int64_t dst_ld,
                           int64_t rows, int64_t cols) {
  struct { uint32_t rows, cols, src_off, src_ld, dst_off, dst_ld; } p{
      u32(rows), u32(cols), off(src), u32(src_ld), off(dst), u32(dst_ld)};
  run_1d<shaders::nn_copy2d>(src, {rd(src), wr(dst)}, p, rows * cols, 256);
}

void VulkanKernels::unary(UnaryOp op, float alpha, const Tensor& x, const Tensor& y) {
  struct { uint32_t n, x_off, y_off, op; float alpha; } p{u32(x.numel()), off(x), off(y), uint32_t(op), alpha};
  run_1d<shaders::nn_unary>(x, {rd(x), wr(y)}, p, x.numel(), 256);
}

void VulkanKernels::unary_backward(UnaryOp op, float alpha, const Tensor& x, const Tensor& gy,
                                   const Tensor& gx) {
  struct { uint32_t n, x_off, gy_off, gx_off, op; float alpha; } p{
      u32(x.numel()), off(x), off(gy), off(gx), uint32_t(op), alpha};
  run_1d<shaders::nn_unary_backward>(x, {rd(x), rd(gy), wr(gx)}, p, x.numel(), 256);
}

void VulkanKernels::binary(BinaryOp op, const Tensor& a, const Tensor& b, const Tensor& y) {
  struct { uint32_t n, nb, a_off, b_off, y_off, op; } p{
      u32(a.numel()), u32(b.numel()), off(a), off(b), off(y), uint32_t(op)};
  // y may alias a (in-place accumulation): bind it read-write.
  run_1d<shaders::nn_binary>(a, {rd(a), rd(b), a.buffer() == y.buffer() ? rw(y) : wr(y)}, p, a.numel(), 256);
}

void VulkanKernels::adam(const Tensor& param, const Tensor& grad, const Tensor& m, const Tensor& v,
                         const AdamStep& s) {
  struct {
    uint32_t n, p_off, g_off, m_off, v_off, decoupled;
    float lr, beta1, beta2, eps, weight_decay, bc1, bc2;
  } p{u32(param.numel()), off(param), off(grad), off(m), off(v), s.decoupled ? 1u : 0u,
      s.lr, s.beta1, s.beta2, s.eps, s.weight_decay, s.bias_correction1, s.bias_correction2};
  run_1d<shaders::optim_adam>(param, {rw(param), rd(grad), rw(m), rw(v)}, p, param.numel(), 256);
}

}  // namespace trafficloc::tensor::vulkan
