// The kernels behind the ops, listed once: kernels.hpp turns this list into the abstract
// interface `Kernels`, cpu/cpu_kernels.hpp and vulkan/vulkan_kernels.hpp into their override
// lists. Adding a kernel is one entry here plus its definition in each backend (see
// docs/adding_an_op.md). No include guard: it is included several times with different macros.
//
//   TL_KERNEL(name, (parameters))
//     void name(parameters): every backend implements it.
//   TL_KERNEL_OPTIONAL(name, (parameters), cpu, vulkan)
//     bool name(parameters) where a backend may have a faster fused version: the default
//     returns false (the op then runs its general formulation); cpu / vulkan is 1 where that
//     backend overrides it, 0 where it keeps the default.
//
// Tensors passed to kernels are contiguous; shapes are the flattened extents each kernel needs.

TL_KERNEL(fill, (const Tensor& y, double value))
// dst[r*dst_ld + c] = src[r*src_ld + c] for r < rows, c < cols (element offsets in the views).
TL_KERNEL(copy2d, (const Tensor& src, int64_t src_ld, const Tensor& dst, int64_t dst_ld,
                   int64_t rows, int64_t cols))
// y[i] = x[i] stored as y's dtype (same element count): f32 <-> f64 on the CPU, f16 <-> f32 on
// Vulkan.
TL_KERNEL(convert, (const Tensor& x, const Tensor& y))
TL_KERNEL(unary, (UnaryOp op, float alpha, const Tensor& x, const Tensor& y))
TL_KERNEL(unary_backward, (UnaryOp op, float alpha, const Tensor& x, const Tensor& gy,
                           const Tensor& gx))
// y[i] = a[i] op b[i % b.numel()]
TL_KERNEL(binary, (BinaryOp op, const Tensor& a, const Tensor& b, const Tensor& y))
// x viewed as (outer, n, inner) -> y (outer, inner); argmax (I32) only for Max.
TL_KERNEL(reduce, (ReduceOp op, const Tensor& x, int64_t outer, int64_t n, int64_t inner,
                   const Tensor& y, const Tensor& argmax))
TL_KERNEL(reduce_backward, (ReduceOp op, const Tensor& gy, const Tensor& argmax, int64_t outer,
                            int64_t n, int64_t inner, const Tensor& gx))
// Reduction over k of x (outer, n, inner) restricted to the elements whose mask (I32, nonzero =
// kept) is set: mask is (outer, n, inner), or (outer, n) broadcast over inner when
// mask_broadcast. y (outer, inner); aux (I32, outer, inner) = the count of kept elements for
// Sum/Mean, the argmax (first on ties, -1 when none is kept) for Max. Nothing kept gives 0.
TL_KERNEL(masked_reduce, (ReduceOp op, const Tensor& x, const Tensor& mask, bool mask_broadcast,
                          int64_t outer, int64_t n, int64_t inner, const Tensor& y,
                          const Tensor& aux))
// gx (outer, n, inner) from gy (outer, inner): kept elements get gy (Sum), gy / count (Mean),
// the argmax gets gy (Max); all others 0.
TL_KERNEL(masked_reduce_backward, (ReduceOp op, const Tensor& gy, const Tensor& mask,
                                   bool mask_broadcast, const Tensor& aux, int64_t outer,
                                   int64_t n, int64_t inner, const Tensor& gx))
TL_KERNEL(softmax, (bool log, const Tensor& x, const Tensor& y, int64_t rows, int64_t cols))
TL_KERNEL(softmax_backward, (bool log, const Tensor& y, const Tensor& gy, const Tensor& gx,
                             int64_t rows, int64_t cols))
TL_KERNEL(layer_norm, (const Tensor& x, const Tensor& gamma, const Tensor& beta, float eps,
                       const Tensor& y, const Tensor& mean, const Tensor& rstd, int64_t rows,
                       int64_t cols))
TL_KERNEL(layer_norm_backward, (const Tensor& x, const Tensor& gamma, const Tensor& mean,
                                const Tensor& rstd, const Tensor& gy, const Tensor& gx,
                                const Tensor& ggamma, const Tensor& gbeta, int64_t rows,
                                int64_t cols))
// x (outer, n, inner), norm (outer, inner) = max(|x|, eps)
TL_KERNEL(l2_normalize, (const Tensor& x, const Tensor& y, const Tensor& norm, int64_t outer,
                         int64_t n, int64_t inner, float eps))
TL_KERNEL(l2_normalize_backward, (const Tensor& y, const Tensor& norm, const Tensor& gy,
                                  const Tensor& gx, int64_t outer, int64_t n, int64_t inner))
// q (B,Lq,H*D), k/v (B,Lk,H*D) -> o (B,Lq,H*D), lse (B,H,Lq) = logsumexp of scaled logits.
TL_KERNEL(attention_forward, (const Tensor& q, const Tensor& k, const Tensor& v,
                              const Tensor& o, const Tensor& lse, int64_t B, int64_t Lq,
                              int64_t Lk, int64_t H, int64_t D, float scale))
// In place on s (H, Lq, Lk) holding q.k: s = exp(scale*s - lse[h, q]).
TL_KERNEL(attention_probs, (const Tensor& s, const Tensor& lse, int64_t H, int64_t Lq,
                            int64_t Lk, float scale))
// In place on dp (H,Lq,Lk): dp = scale * p * (dp - sum_d dO*O) (o, go: (Lq, H*D)).
TL_KERNEL(attention_dscores, (const Tensor& p, const Tensor& dp, const Tensor& o,
                              const Tensor& go, int64_t H, int64_t Lq, int64_t Lk, int64_t D,
                              float scale))
// Whole attention backward where a backend has a fused version (CPU: per head, heads in
// parallel). head_to_logit[h] = position of head h in glogits (B, nl, Lq, Lk) or -1.
// Returns false when the backend has none (the op then runs the GEMM formulation).
TL_KERNEL_OPTIONAL(attention_backward,
                   (const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& o,
                    const Tensor& lse, const Tensor& go, const Tensor& glogits,
                    const std::vector<int>& head_to_logit, const Tensor& gq, const Tensor& gk,
                    const Tensor& gv, int64_t B, int64_t Lq, int64_t Lk, int64_t H, int64_t D,
                    float scale),
                   1, 1)
// cols (N, C*kh*kw, Ho*Wo)
TL_KERNEL(im2col, (const Tensor& x, const Tensor& cols, const ConvGeom& g))
// y = conv2d(x, w) + bias as an implicit GEMM, without storing the im2col matrix, where a
// backend has one (Vulkan). Returns false when it has none (the op then runs im2col + GEMM).
TL_KERNEL_OPTIONAL(conv2d_implicit,
                   (const Tensor& x, const Tensor& w, const Tensor& bias, const Tensor& y,
                    const ConvGeom& g),
                   0, 1)
TL_KERNEL(col2im, (const Tensor& cols, const Tensor& x, const ConvGeom& g))
TL_KERNEL(depthwise_conv, (const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y,
                           const ConvGeom& g))
TL_KERNEL(depthwise_conv_backward, (const Tensor& x, const Tensor& w, const Tensor& gy,
                                    const Tensor& gx, const Tensor& gw, const ConvGeom& g))
// x (P, H, W) -> y, idx (P, H/2, W/2); idx in 0..3 = which of the 2x2.
TL_KERNEL(max_pool2x2, (const Tensor& x, const Tensor& y, const Tensor& idx, int64_t P,
                        int64_t H, int64_t W))
TL_KERNEL(max_pool2x2_backward, (const Tensor& gy, const Tensor& idx, const Tensor& gx,
                                 int64_t P, int64_t H, int64_t W))
// Bilinear x2 on (P, H, W) planes; half_pixel: source (o + 0.5) / 2 - 0.5, else o / 2 (TF's
// legacy ResizeBilinear).
TL_KERNEL(upsample2x, (const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W,
                       bool half_pixel))
TL_KERNEL(upsample2x_backward, (const Tensor& gy, const Tensor& gx, int64_t P, int64_t H,
                                int64_t W, bool half_pixel))
// y (P, Ho, Wo) = x (P, H, W) moved by (top, left), zeros outside; negative offsets crop
// (the backward of a zero pad).
TL_KERNEL(pad2d, (const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W, int64_t Ho,
                  int64_t Wo, int64_t top, int64_t left))
// y (contiguous, of `shape`) [i_0, ..., i_r-1] = x[sum_j i_j * strides[j]], strides in elements
// of x in y's axis order, rank <= 8: a permutation of x's axes (its backward permutes back).
TL_KERNEL(permute, (const Tensor& x, const Tensor& y, const std::vector<int64_t>& shape,
                    const std::vector<int64_t>& strides))
TL_KERNEL(gather_rows, (const Tensor& x, const Tensor& index, const Tensor& y, int64_t M,
                        int64_t C))
// gx[r] = sum of gy[positions[offsets[r] .. offsets[r+1])]
TL_KERNEL(gather_rows_backward, (const Tensor& gy, const Tensor& offsets,
                                 const Tensor& positions, const Tensor& gx, int64_t R,
                                 int64_t C))
// members of group g: members[offsets[g] .. offsets[g+1])
TL_KERNEL(scatter_rows, (bool max, const Tensor& x, const Tensor& offsets,
                         const Tensor& members, const Tensor& y, const Tensor& argmax,
                         int64_t G, int64_t C))
TL_KERNEL(scatter_rows_backward, (bool max, const Tensor& gy, const Tensor& group_of_row,
                                  const Tensor& offsets, const Tensor& argmax, const Tensor& gx,
                                  int64_t R, int64_t C))
// scores (M, H, W) -> y (M, 2), centre (M) I32 = flat argmax.
TL_KERNEL(window_soft_argmax, (const Tensor& s, const Tensor& y, const Tensor& centre,
                               int64_t M, int64_t H, int64_t W, int64_t radius,
                               float inv_temperature))
TL_KERNEL(window_soft_argmax_backward, (const Tensor& s, const Tensor& centre, const Tensor& y,
                                        const Tensor& gy, const Tensor& gs, int64_t M, int64_t H,
                                        int64_t W, int64_t radius, float inv_temperature))
// In place on param, m, v.
TL_KERNEL(adam, (const Tensor& param, const Tensor& grad, const Tensor& m, const Tensor& v,
                 const AdamStep& step))
