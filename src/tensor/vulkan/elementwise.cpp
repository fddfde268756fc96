// Vulkan kernels: fill, copies, unary and binary elementwise ops, Adam.
#include <cstring>
#include <vector>

#include "trafficloc/core/half.hpp"

#include "dispatch.hpp"
#include "vulkan_kernels.hpp"

namespace trafficloc::tensor::vulkan {

void VulkanKernels::fill(const Tensor& y, double value) {
  uint32_t bits;
  if (y.dtype() == DType::I32) {
    const int32_t v = static_cast<int32_t>(value);
    std::memcpy(&bits, &v, 4);
  } else if (y.dtype() == DType::F16) {
    const uint32_t h = float_to_half(static_cast<float>(value));
    bits = h | (h << 16);
    // A fill command covers whole 4-byte words: an f16 view at an odd element offset or of an
    // odd length is written from the host instead.
    if (y.slice().offset % 4 != 0 || y.bytes() % 4 != 0) {
      const std::vector<uint16_t> halves(static_cast<std::size_t>(y.numel()), static_cast<uint16_t>(h));
      y.backend().upload(y.slice(), halves.data(), y.bytes());
      return;
    }
  } else {
    bits = vk::float_bits(static_cast<float>(value));
  }
  context_of(y).fill(y.slice(), y.bytes(), bits);
}

void VulkanKernels::copy2d(const Tensor& src, int64_t src_ld, const Tensor& dst, int64_t dst_ld,
                           int64_t rows, int64_t cols) {
  // Rows of 64 elements or more (concatenating channels or tokens): a transfer command, a
  // memcpy per row on CPU devices instead of a bounds-checked load and store per element.
  if (cols >= 64 && src.buffer() != dst.buffer()) {
    const std::size_t e = src.element_bytes();
    context_of(src).copy_rows(src.slice(), std::size_t(src_ld) * e, dst.slice(), std::size_t(dst_ld) * e,
                              std::size_t(rows), std::size_t(cols) * e);
    return;
  }
  struct { uint32_t rows, cols, src_off, src_ld, dst_off, dst_ld; } p{
      u32(rows), u32(cols), off(src), u32(src_ld), off(dst), u32(dst_ld)};
  run_1d<shaders::nn_copy2d>(src, {rd(src), wr(dst)}, p, rows * cols, 256);
}

void VulkanKernels::convert(const Tensor& x, const Tensor& y) {
  TL_CHECK(
      (x.dtype() == DType::F16) != (y.dtype() == DType::F16) && (x.dtype() == DType::F32 || y.dtype() == DType::F32),
      "convert: Vulkan converts between f16 and f32, not " << to_string(x.dtype()) << " to " << to_string(y.dtype()));
  // The fp16-storage build reads and writes both types; which way is a specialization constant.
  const Tensor& half = x.dtype() == DType::F16 ? x : y;
  struct {
    uint32_t n, x_off, y_off;
  } p{u32(x.numel()), off(x), off(y)};
  run_1d<shaders::nn_convert>(half, {rd(x), wr(y)}, p, x.numel(), 256, {x.dtype() == DType::F16 ? 1u : 0u});
}

void VulkanKernels::unary(UnaryOp op, float alpha, const Tensor& x, const Tensor& y) {
  struct { uint32_t n, x_off, y_off; float alpha; } p{u32(x.numel()), off(x), off(y), alpha};
  if (p.n % 4 == 0 && p.x_off % 4 == 0 && p.y_off % 4 == 0) {
    const decltype(p) p4{p.n / 4, p.x_off / 4, p.y_off / 4, alpha};
    run_1d<shaders::nn_unary_vec4>(x, {rd(x), wr(y)}, p4, p4.n, 256, {uint32_t(op)});
    return;
  }
  run_1d<shaders::nn_unary>(x, {rd(x), wr(y)}, p, x.numel(), 256, {uint32_t(op)});
}

void VulkanKernels::unary_backward(UnaryOp op, float alpha, const Tensor& x, const Tensor& gy,
                                   const Tensor& gx) {
  struct { uint32_t n, x_off, gy_off, gx_off; float alpha; } p{u32(x.numel()), off(x), off(gy), off(gx), alpha};
  run_1d<shaders::nn_unary_backward>(x, {rd(x), rd(gy), wr(gx)}, p, x.numel(), 256, {uint32_t(op)});
}

void VulkanKernels::binary(BinaryOp op, const Tensor& a, const Tensor& b, const Tensor& y) {
  struct { uint32_t n, nb, a_off, b_off, y_off; } p{u32(a.numel()), u32(b.numel()), off(a), off(b), off(y)};
  const std::vector<uint32_t> spec{uint32_t(op), b.numel() != a.numel() ? 1u : 0u};
  // y may alias a (in-place accumulation): bind it read-write.
  const vk::Binding out = a.buffer() == y.buffer() ? rw(y) : wr(y);
  if (p.n % 4 == 0 && p.nb % 4 == 0 && p.a_off % 4 == 0 && p.b_off % 4 == 0 && p.y_off % 4 == 0) {
    const decltype(p) p4{p.n / 4, p.nb / 4, p.a_off / 4, p.b_off / 4, p.y_off / 4};
    run_1d<shaders::nn_binary_vec4>(a, {rd(a), rd(b), out}, p4, p4.n, 256, spec);
    return;
  }
  run_1d<shaders::nn_binary>(a, {rd(a), rd(b), out}, p, a.numel(), 256, spec);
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
