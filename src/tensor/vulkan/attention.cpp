// Vulkan kernels for attention: the fused forward (texel-buffer or storage-buffer loads), the
// fused backward (texel layouts), and the elementwise steps of the GEMM formulation of the
// backward that the op falls back to for other layouts.
#include <algorithm>

#include "dispatch.hpp"
#include "host_fallback.hpp"
#include "vulkan_kernels.hpp"

namespace trafficloc::tensor::vulkan {

void VulkanKernels::attention_forward(const Tensor& q, const Tensor& k, const Tensor& v,
                                      const Tensor& o, const Tensor& lse, int64_t B, int64_t Lq,
                                      int64_t Lk, int64_t H, int64_t D, float scale) {
  TL_CHECK(D <= 256, "attention: head dimension " << D << " above the fused kernel's 256");
  TL_CHECK(B <= 65535 && H <= 65535, "attention: too many batches or heads for one dispatch");
  vk::Context& ctx = context_of(q);
  const int64_t C = H * D;
  const uint32_t gx = u32((Lq + 15) / 16);
  // Texel-buffer loads of K and V where the layout allows it and the device's texel-buffer
  // limit covers the buffers; storage-buffer loads otherwise.
  const uint64_t texels =
      std::max(k.buffer()->size_bytes() - base_bytes(k, true), v.buffer()->size_bytes() - base_bytes(v, true)) / 16;
  const bool texel = D % 4 == 0 && k.offset() % 4 == 0 && v.offset() % 4 == 0 &&
                     texels <= ctx.device().max_texel_buffer_elements;
  if (texel) {
    struct { uint32_t Lq, Lk, H, C, q_off, k_off4, v_off4, o_off, l_off; float scale; } p{
        u32(Lq), u32(Lk), u32(H), u32(C), off(q), texel_off4(k), texel_off4(v), off(o), off(lse), scale};
    // 8 invocations x 6 queries each per workgroup (QB in the shader).
    dispatch<shaders::nn_attention_texel>(q, {u32(D)}, {rd(q), texel_rd(k), texel_rd(v), wr(o), wr(lse)}, p,
                                          u32((Lq + 47) / 48), u32(H), u32(B));
    return;
  }
  if (!binds(q, 5)) return on_host(&detail::Kernels::attention_forward, q, q, k, v, o, lse, B, Lq, Lk, H, D, scale);
  struct { uint32_t Lq, Lk, H, C, q_off, k_off, v_off, o_off, l_off; float scale; } p{
      u32(Lq), u32(Lk), u32(H), u32(C), off(q), off(k), off(v), off(o), off(lse), scale};
  // The head dimension is a specialization constant: registers for q and the accumulator.
  dispatch<shaders::nn_attention>(q, {u32(D)}, {rd(q), rd(k), rd(v), wr(o), wr(lse)}, p, gx, u32(H), u32(B));
}

bool VulkanKernels::attention_backward(const Tensor& q, const Tensor& k, const Tensor& v,
                                       const Tensor& o, const Tensor& lse, const Tensor& go,
                                       const Tensor& glogits, const std::vector<int>& head_to_logit,
                                       const Tensor& gq, const Tensor& gk, const Tensor& gv,
                                       int64_t B, int64_t Lq, int64_t Lk, int64_t H, int64_t D,
                                       float scale) {
  vk::Context& ctx = context_of(q);
  int64_t nl = 0;
  for (int s : head_to_logit) nl += s >= 0;
  // The fused kernels read q, k, v, dO as RGBA32F texels and take at most 8 logit slots.
  bool fits = D % 4 == 0 && D <= 128 && (nl == 0 || H <= 8) && B <= 65535 && H <= 65535 && binds(q, 5);
  for (const Tensor* t : {&q, &k, &v, &go}) {
    fits = fits && t->offset() % 4 == 0 &&
           (t->buffer()->size_bytes() - base_bytes(*t, true)) / 16 <= ctx.device().max_texel_buffer_elements;
  }
  if (!fits) return false;
  const int64_t C = H * D;
  // rowdot[b, h, i] = <dO, O> of each output row.
  Tensor rowdot = Tensor::empty(q.backend(), {B * H * Lq}, q.dtype());
  for (int64_t b = 0; b < B; ++b) {
    const Tensor ob = o.view({o.numel()}).rows(b * Lq * C, (b + 1) * Lq * C);
    const Tensor gb = go.view({go.numel()}).rows(b * Lq * C, (b + 1) * Lq * C);
    const Tensor rb = rowdot.rows(b * H * Lq, (b + 1) * H * Lq);
    struct { uint32_t H, Lq, Lk, D, p_off, dp_off, o_off, go_off, rd_off; float scale; } pr{
        u32(H), u32(Lq), u32(Lk), u32(D), off(ob), off(ob), off(ob), off(gb), off(rb), scale};
    run_1d<shaders::nn_attention_dscores>(ob, {rd(ob), rw(rb), rd(ob), rd(gb), rw(rb)}, pr, H * Lq, 64, {0u});
  }
  struct Push {
    uint32_t Lq, Lk, H, C, q_off4, k_off4, v_off4, go_off4, l_off, rd_off, glog_off, nl, out_off, out2_off;
    float scale;
    int32_t logit_slot[8];
  } p{u32(Lq), u32(Lk), u32(H), u32(C), texel_off4(q), texel_off4(k), texel_off4(v), texel_off4(go),
      off(lse), off(rowdot), off(glogits), u32(nl), off(gk), off(gv), scale, {-1, -1, -1, -1, -1, -1, -1, -1}};
  for (int64_t h = 0; h < std::min<int64_t>(H, 8); ++h) p.logit_slot[h] = head_to_logit[h];
  dispatch<shaders::nn_attention_backward_kv>(
      q, {u32(D)},
      {texel_rd(q), texel_rd(k), texel_rd(v), texel_rd(go), rd(lse), rd(rowdot), rd(glogits), wr(gk), wr(gv)},
      p, u32((Lk + 31) / 32), u32(H), u32(B));  // 8 lanes x 4 keys
  p.out_off = off(gq);
  p.out2_off = 0;
  dispatch<shaders::nn_attention_backward_q>(
      q, {u32(D)},
      {texel_rd(q), texel_rd(k), texel_rd(v), texel_rd(go), rd(lse), rd(rowdot), rd(glogits), wr(gq)},
      p, u32((Lq + 31) / 32), u32(H), u32(B));  // 8 lanes x 4 queries
  return true;
}

namespace {
// Rows (head, query) over workgroup y (and z past 65535), keys over x.
void row_grid(int64_t rows, int64_t Lk, uint32_t& gx, uint32_t& gy, uint32_t& gz) {
  gx = u32((Lk + 63) / 64);
  gy = static_cast<uint32_t>(std::min<int64_t>(rows, 65535));
  gz = u32((rows + gy - 1) / gy);
}
}  // namespace

void VulkanKernels::attention_probs(const Tensor& s, const Tensor& lse, int64_t H, int64_t Lq,
                                    int64_t Lk, float scale) {
  struct { uint32_t rows, Lk, s_off, l_off; float scale; } p{u32(H * Lq), u32(Lk), off(s), off(lse), scale};
  uint32_t gx, gy, gz;
  row_grid(H * Lq, Lk, gx, gy, gz);
  dispatch<shaders::nn_attention_probs>(s, {}, {rw(s), rd(lse)}, p, gx, gy, gz);
}

void VulkanKernels::attention_dscores(const Tensor& prob, const Tensor& dp, const Tensor& o,
                                      const Tensor& go, int64_t H, int64_t Lq, int64_t Lk,
                                      int64_t D, float scale) {
  if (!binds(prob, 5)) return on_host(&detail::Kernels::attention_dscores, prob, prob, dp, o, go, H, Lq, Lk, D, scale);
  Tensor rowdot = Tensor::empty(prob.backend(), {H * Lq}, prob.dtype());
  struct { uint32_t H, Lq, Lk, D, p_off, dp_off, o_off, go_off, rd_off; float scale; } p{
      u32(H), u32(Lq), u32(Lk), u32(D), off(prob), off(dp), off(o), off(go), off(rowdot), scale};
  // Mode 0: the row dot products; mode 1: the score gradients.
  run_1d<shaders::nn_attention_dscores>(prob, {rd(prob), rw(dp), rd(o), rd(go), rw(rowdot)}, p, H * Lq, 64, {0u});
  uint32_t gx, gy, gz;
  row_grid(H * Lq, Lk, gx, gy, gz);
  dispatch<shaders::nn_attention_dscores>(prob, {1u}, {rd(prob), rw(dp), rd(o), rd(go), rw(rowdot)}, p, gx, gy, gz,
                                          64);  // row_grid's 64 keys per workgroup
}

}  // namespace trafficloc::tensor::vulkan
