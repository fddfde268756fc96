// Vulkan kernels: axis permutation, row gather/scatter and window soft-argmax.
#include "dispatch.hpp"
#include "host_fallback.hpp"
#include "vulkan_kernels.hpp"

namespace trafficloc::tensor::vulkan {

void VulkanKernels::permute(const Tensor& x, const Tensor& y, const std::vector<int64_t>& shape,
                            const std::vector<int64_t>& strides) {
  TL_CHECK(shape.size() <= 8, "permute: rank " << shape.size() << " above the kernel's 8");
  struct { uint32_t n, rank, x_off, y_off, shape[8], stride[8]; } p{u32(y.numel()), u32(int64_t(shape.size())), off(x), off(y), {}, {}};
  for (std::size_t j = 0; j < shape.size(); ++j) {
    p.shape[j] = u32(shape[j]);
    p.stride[j] = u32(strides[j]);
  }
  run_1d<shaders::nn_permute>(x, {rd(x), wr(y)}, p, y.numel(), 256);
}

void VulkanKernels::gather_rows(const Tensor& x, const Tensor& index, const Tensor& y, int64_t M,
                                int64_t C) {
  struct { uint32_t M, C, x_off, i_off, y_off; } p{u32(M), u32(C), off(x), off(index), off(y)};
  if (p.C % 4 == 0 && p.x_off % 4 == 0 && p.y_off % 4 == 0) {  // vec4 rows (see binary_vec4.comp)
    const decltype(p) p4{p.M, p.C / 4, p.x_off / 4, p.i_off, p.y_off / 4};
    run_1d<shaders::nn_gather_rows_vec4>(x, {rd(x), rd(index), wr(y)}, p4, M * (C / 4), 256);
    return;
  }
  run_1d<shaders::nn_gather_rows>(x, {rd(x), rd(index), wr(y)}, p, M * C, 256);
}

void VulkanKernels::gather_rows_backward(const Tensor& gy, const Tensor& offsets,
                                         const Tensor& positions, const Tensor& gx, int64_t R,
                                         int64_t C) {
  struct { uint32_t R, C, gy_off, o_off, p_off, gx_off; } p{
      u32(R), u32(C), off(gy), off(offsets), off(positions), off(gx)};
  run_1d<shaders::nn_gather_rows_backward>(gy, {rd(gy), rd(offsets), rd(positions), wr(gx)}, p, R * C, 256);
}

void VulkanKernels::scatter_rows(bool max, const Tensor& x, const Tensor& offsets,
                                 const Tensor& members, const Tensor& y, const Tensor& argmax,
                                 int64_t G, int64_t C) {
  if (!binds(x, 5)) return on_host(&detail::Kernels::scatter_rows, x, max, x, offsets, members, y, argmax, G, C);
  struct { uint32_t G, C, x_off, o_off, m_off, y_off, a_off; } p{
      u32(G), u32(C), off(x), off(offsets), off(members), off(y), off(argmax)};
  const std::vector<uint32_t> is_max{max ? 1u : 0u};
  if (p.C % 4 == 0 && p.x_off % 4 == 0 && p.y_off % 4 == 0 && p.a_off % 4 == 0) {  // vec4 rows
    const decltype(p) p4{p.G, p.C / 4, p.x_off / 4, p.o_off, p.m_off, p.y_off / 4, p.a_off / 4};
    run_1d<shaders::nn_scatter_rows_vec4>(x, {rd(x), rd(offsets), rd(members), wr(y), wr(argmax)}, p4, G * (C / 4), 64,
                                          is_max);
    return;
  }
  run_1d<shaders::nn_scatter_rows>(x, {rd(x), rd(offsets), rd(members), wr(y), wr(argmax)}, p, G * C, 64, is_max);
}

void VulkanKernels::scatter_rows_backward(bool max, const Tensor& gy, const Tensor& group_of_row,
                                          const Tensor& offsets, const Tensor& argmax,
                                          const Tensor& gx, int64_t R, int64_t C) {
  if (!binds(gy, 5))
    return on_host(&detail::Kernels::scatter_rows_backward, gy, max, gy, group_of_row, offsets, argmax, gx, R, C);
  struct { uint32_t R, C, gy_off, g_off, o_off, a_off, gx_off; } p{
      u32(R), u32(C), off(gy), off(group_of_row), off(offsets), off(argmax), off(gx)};
  run_1d<shaders::nn_scatter_rows_backward>(gy, {rd(gy), rd(group_of_row), rd(offsets), rd(argmax), wr(gx)}, p,
         R * C, 256, {max ? 1u : 0u});
}

void VulkanKernels::window_soft_argmax(const Tensor& s, const Tensor& y, const Tensor& centre,
                                       int64_t M, int64_t H, int64_t W, int64_t radius,
                                       float inv_temperature) {
  if (!binds(s, 5))
    return on_host(&detail::Kernels::window_soft_argmax, s, s, y, centre, M, H, W, radius, inv_temperature);
  struct { uint32_t M, H, W, radius, s_off, y_off, c_off, gy_off, gs_off; float inv_t; } p{
      u32(M), u32(H), u32(W), u32(radius), off(s), off(y), off(centre), off(y), off(s), inv_temperature};
  // Unused backward bindings point at the forward's own buffers. Mode 0: forward.
  run_1d<shaders::match_window_soft_argmax>(s, {rd(s), rw(y), rw(centre), rd(y), wr(y)}, p, M, 16, {0u});
}

void VulkanKernels::window_soft_argmax_backward(const Tensor& s, const Tensor& centre,
                                                const Tensor& y, const Tensor& gy,
                                                const Tensor& gs, int64_t M, int64_t H, int64_t W,
                                                int64_t radius, float inv_temperature) {
  if (!binds(s, 5))
    return on_host(&detail::Kernels::window_soft_argmax_backward, s, s, centre, y, gy, gs, M, H, W, radius,
                   inv_temperature);
  struct { uint32_t M, H, W, radius, s_off, y_off, c_off, gy_off, gs_off; float inv_t; } p{
      u32(M), u32(H), u32(W), u32(radius), off(s), off(y), off(centre), off(gy), off(gs), inv_temperature};
  run_1d<shaders::match_window_soft_argmax>(s, {rd(s), rw(y), rw(centre), rd(gy), wr(gs)}, p, M, 16, {1u});
}

}  // namespace trafficloc::tensor::vulkan
