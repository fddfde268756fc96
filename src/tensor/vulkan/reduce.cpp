// Vulkan kernels: reductions (plain and masked), softmax, LayerNorm, L2 normalisation.
#include "dispatch.hpp"
#include "host_fallback.hpp"
#include "vulkan_kernels.hpp"

namespace trafficloc::tensor::vulkan {

void VulkanKernels::reduce(ReduceOp op, const Tensor& x, int64_t outer, int64_t n, int64_t inner,
                           const Tensor& y, const Tensor& argmax) {
  const Tensor& idx = argmax.defined() ? argmax : y;
  struct { uint32_t outer, n, inner, x_off, y_off, i_off; } p{u32(outer), u32(n), u32(inner), off(x), off(y), off(idx)};
  run_1d<shaders::nn_reduce>(x, {rd(x), wr(y), wr(idx)}, p, outer * inner, 64, {uint32_t(op)});
}

void VulkanKernels::reduce_backward(ReduceOp op, const Tensor& gy, const Tensor& argmax,
                                    int64_t outer, int64_t n, int64_t inner, const Tensor& gx) {
  const Tensor& idx = argmax.defined() ? argmax : gy;
  struct { uint32_t outer, n, inner, gy_off, i_off, gx_off; } p{u32(outer), u32(n), u32(inner), off(gy), off(idx), off(gx)};
  run_1d<shaders::nn_reduce_backward>(gy, {rd(gy), rd(idx), wr(gx)}, p, outer * n * inner, 256, {uint32_t(op)});
}

void VulkanKernels::masked_reduce(ReduceOp op, const Tensor& x, const Tensor& mask,
                                  bool mask_broadcast, int64_t outer, int64_t n, int64_t inner,
                                  const Tensor& y, const Tensor& aux) {
  struct { uint32_t outer, n, inner, x_off, m_off, y_off, a_off, mask_broadcast; } p{
      u32(outer), u32(n), u32(inner), off(x), off(mask), off(y), off(aux), mask_broadcast ? 1u : 0u};
  run_1d<shaders::nn_masked_reduce>(x, {rd(x), rd(mask), wr(y), wr(aux)}, p, outer * inner, 64, {uint32_t(op)});
}

void VulkanKernels::masked_reduce_backward(ReduceOp op, const Tensor& gy, const Tensor& mask,
                                           bool mask_broadcast, const Tensor& aux, int64_t outer,
                                           int64_t n, int64_t inner, const Tensor& gx) {
  struct { uint32_t outer, n, inner, gy_off, m_off, a_off, gx_off, mask_broadcast; } p{
      u32(outer), u32(n), u32(inner), off(gy), off(mask), off(aux), off(gx), mask_broadcast ? 1u : 0u};
  run_1d<shaders::nn_masked_reduce_backward>(gy, {rd(gy), rd(mask), rd(aux), wr(gx)}, p, outer * n * inner, 256,
                                             {uint32_t(op)});
}

void VulkanKernels::softmax(bool log, const Tensor& x, const Tensor& y, int64_t rows, int64_t cols) {
  struct { uint32_t rows, cols, x_off, y_off, log_out; } p{u32(rows), u32(cols), off(x), off(y), log ? 1u : 0u};
  run_1d<shaders::nn_softmax>(x, {rd(x), wr(y)}, p, rows, 64);
}

void VulkanKernels::softmax_backward(bool log, const Tensor& y, const Tensor& gy, const Tensor& gx,
                                     int64_t rows, int64_t cols) {
  struct { uint32_t rows, cols, y_off, gy_off, gx_off, log_out; } p{
      u32(rows), u32(cols), off(y), off(gy), off(gx), log ? 1u : 0u};
  run_1d<shaders::nn_softmax_backward>(y, {rd(y), rd(gy), wr(gx)}, p, rows, 64);
}

void VulkanKernels::layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, float eps,
                               const Tensor& y, const Tensor& mean, const Tensor& rstd,
                               int64_t rows, int64_t cols) {
  if (!binds(x, 6)) return on_host(&detail::Kernels::layer_norm, x, x, gamma, beta, eps, y, mean, rstd, rows, cols);
  struct { uint32_t rows, cols, x_off, g_off, b_off, y_off, m_off, r_off; float eps; } p{
      u32(rows), u32(cols), off(x), off(gamma), off(beta), off(y), off(mean), off(rstd), eps};
  run_1d<shaders::nn_layer_norm>(x, {rd(x), rd(gamma), rd(beta), wr(y), wr(mean), wr(rstd)}, p, rows, 64);
}

void VulkanKernels::layer_norm_backward(const Tensor& x, const Tensor& gamma, const Tensor& mean,
                                        const Tensor& rstd, const Tensor& gy, const Tensor& gx,
                                        const Tensor& ggamma, const Tensor& gbeta, int64_t rows,
                                        int64_t cols) {
  if (!binds(x, 8))
    return on_host(&detail::Kernels::layer_norm_backward, x, x, gamma, mean, rstd, gy, gx, ggamma, gbeta, rows, cols);
  struct { uint32_t rows, cols, x_off, g_off, m_off, r_off, gy_off, gx_off, gg_off, gb_off; } p{
      u32(rows), u32(cols), off(x), off(gamma), off(mean), off(rstd), off(gy), off(gx), off(ggamma), off(gbeta)};
  // Mode 0: the input gradient per row; mode 1: the gamma and beta gradients per column.
  run_1d<shaders::nn_layer_norm_backward>(x,
         {rd(x), rd(gamma), rd(mean), rd(rstd), rd(gy), wr(gx), wr(ggamma), wr(gbeta)}, p, rows, 64, {0u});
  run_1d<shaders::nn_layer_norm_backward>(x,
         {rd(x), rd(gamma), rd(mean), rd(rstd), rd(gy), wr(gx), wr(ggamma), wr(gbeta)}, p, cols, 64, {1u});
}

void VulkanKernels::l2_normalize(const Tensor& x, const Tensor& y, const Tensor& norm,
                                 int64_t outer, int64_t n, int64_t inner, float eps) {
  struct { uint32_t outer, n, inner, x_off, y_off, n_off; float eps; } p{
      u32(outer), u32(n), u32(inner), off(x), off(y), off(norm), eps};
  run_1d<shaders::nn_l2_normalize>(x, {rd(x), wr(y), wr(norm)}, p, outer * inner, 64);
}

void VulkanKernels::l2_normalize_backward(const Tensor& y, const Tensor& norm, const Tensor& gy,
                                          const Tensor& gx, int64_t outer, int64_t n,
                                          int64_t inner) {
  struct { uint32_t outer, n, inner, y_off, n_off, gy_off, gx_off; } p{
      u32(outer), u32(n), u32(inner), off(y), off(norm), off(gy), off(gx)};
  run_1d<shaders::nn_l2_normalize_backward>(y, {rd(y), rd(norm), rd(gy), wr(gx)}, p, outer * inner, 64);
}

}  // namespace trafficloc::tensor::vulkan
