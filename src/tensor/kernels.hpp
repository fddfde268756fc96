#pragma once
// The kernels behind the ops, one interface implemented twice: CPU (templated C++, fp32 and
// fp64, the reference) and Vulkan (GLSL compute shaders, fp32). Tensors passed here are
// contiguous; shapes are given as the flattened extents each kernel needs. GEMMs do not go
// through this interface: see gemm() below.
#include <cstdint>
#include <vector>

#include "trafficloc/core/gemm.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor::detail {

// Codes shared with the shaders (shaders/common/nn_ops.glsl).
enum class UnaryOp : uint32_t { Scale = 0, ReLU = 1, LeakyReLU = 2, GELU = 3, Sigmoid = 4,
                                HardSwish = 5, HardSigmoid = 6 };
enum class BinaryOp : uint32_t { Add = 0, Sub = 1, Mul = 2 };
enum class ReduceOp : uint32_t { Sum = 0, Mean = 1, Max = 2 };

struct AdamStep {
  float lr = 1e-3f, beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f, weight_decay = 0.f;
  float bias_correction1 = 1.f, bias_correction2 = 1.f;  // 1 - beta^t
  bool decoupled = false;  // AdamW
};

class Kernels {
 public:
  virtual ~Kernels() = default;
  virtual void fill(const Tensor& y, double value) = 0;
  // dst[r*dst_ld + c] = src[r*src_ld + c] for r < rows, c < cols (element offsets in the views).
  virtual void copy2d(const Tensor& src, int64_t src_ld, const Tensor& dst, int64_t dst_ld,
                      int64_t rows, int64_t cols) = 0;
  virtual void unary(UnaryOp op, float alpha, const Tensor& x, const Tensor& y) = 0;
  virtual void unary_backward(UnaryOp op, float alpha, const Tensor& x, const Tensor& gy,
                              const Tensor& gx) = 0;
  // y[i] = a[i] op b[i % b.numel()]
  virtual void binary(BinaryOp op, const Tensor& a, const Tensor& b, const Tensor& y) = 0;
  // x viewed as (outer, n, inner) -> y (outer, inner); argmax (I32) only for Max.
  virtual void reduce(ReduceOp op, const Tensor& x, int64_t outer, int64_t n, int64_t inner,
                      const Tensor& y, const Tensor& argmax) = 0;
  virtual void reduce_backward(ReduceOp op, const Tensor& gy, const Tensor& argmax,
                               int64_t outer, int64_t n, int64_t inner, const Tensor& gx) = 0;
  virtual void softmax(bool log, const Tensor& x, const Tensor& y, int64_t rows, int64_t cols) = 0;
  virtual void softmax_backward(bool log, const Tensor& y, const Tensor& gy, const Tensor& gx,
                                int64_t rows, int64_t cols) = 0;
  virtual void layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, float eps,
                          const Tensor& y, const Tensor& mean, const Tensor& rstd, int64_t rows,
                          int64_t cols) = 0;
  virtual void layer_norm_backward(const Tensor& x, const Tensor& gamma, const Tensor& mean,
                                   const Tensor& rstd, const Tensor& gy, const Tensor& gx,
                                   const Tensor& ggamma, const Tensor& gbeta, int64_t rows,
                                   int64_t cols) = 0;
  // x (outer, n, inner), norm (outer, inner) = max(|x|, eps)
  virtual void l2_normalize(const Tensor& x, const Tensor& y, const Tensor& norm, int64_t outer,
                            int64_t n, int64_t inner, float eps) = 0;
  virtual void l2_normalize_backward(const Tensor& y, const Tensor& norm, const Tensor& gy,
                                     const Tensor& gx, int64_t outer, int64_t n,
                                     int64_t inner) = 0;
  // q (B,Lq,H*D), k/v (B,Lk,H*D) -> o (B,Lq,H*D), lse (B,H,Lq) = logsumexp of scaled logits.
  virtual void attention_forward(const Tensor& q, const Tensor& k, const Tensor& v,
                                 const Tensor& o, const Tensor& lse, int64_t B, int64_t Lq,
                                 int64_t Lk, int64_t H, int64_t D, float scale) = 0;
  // In place on s (H, Lq, Lk) holding q.k: s = exp(scale*s - lse[h, q]).
  virtual void attention_probs(const Tensor& s, const Tensor& lse, int64_t H, int64_t Lq,
                               int64_t Lk, float scale) = 0;
  // In place on dp (H,Lq,Lk): dp = scale * p * (dp - sum_d dO*O) (o, go: (Lq, H*D)).
  virtual void attention_dscores(const Tensor& p, const Tensor& dp, const Tensor& o,
                                 const Tensor& go, int64_t H, int64_t Lq, int64_t Lk, int64_t D,
                                 float scale) = 0;
  // Whole attention backward where a backend has a fused version (CPU: per head, heads in
  // parallel). head_to_logit[h] = position of head h in glogits (B, nl, Lq, Lk) or -1.
  // Returns false when the backend has none (the op then runs the GEMM formulation).
  virtual bool attention_backward(const Tensor& /*q*/, const Tensor& /*k*/, const Tensor& /*v*/,
                                  const Tensor& /*o*/, const Tensor& /*lse*/, const Tensor& /*go*/,
                                  const Tensor& /*glogits*/, const std::vector<int>& /*head_to_logit*/,
                                  const Tensor& /*gq*/, const Tensor& /*gk*/, const Tensor& /*gv*/,
                                  int64_t /*B*/, int64_t /*Lq*/, int64_t /*Lk*/, int64_t /*H*/,
                                  int64_t /*D*/, float /*scale*/) {
    return false;
  }
  struct ConvGeom {
    int64_t N, C, H, W, kh, kw, stride, pad, Ho, Wo;
  };
  // cols (N, C*kh*kw, Ho*Wo)
  virtual void im2col(const Tensor& x, const Tensor& cols, const ConvGeom& g) = 0;
  // y = conv2d(x, w) + bias as an implicit GEMM, without storing the im2col matrix, where a
  // backend has one (Vulkan). Returns false when it has none (the op then runs im2col + GEMM).
  virtual bool conv2d_implicit(const Tensor& /*x*/, const Tensor& /*w*/, const Tensor& /*bias*/,
                               const Tensor& /*y*/, const ConvGeom& /*g*/) {
    return false;
  }
  virtual void col2im(const Tensor& cols, const Tensor& x, const ConvGeom& g) = 0;
  virtual void depthwise_conv(const Tensor& x, const Tensor& w, const Tensor& b,
                              const Tensor& y, const ConvGeom& g) = 0;
  virtual void depthwise_conv_backward(const Tensor& x, const Tensor& w, const Tensor& gy,
                                       const Tensor& gx, const Tensor& gw,
                                       const ConvGeom& g) = 0;
  // x (P, H, W) -> y, idx (P, H/2, W/2); idx in 0..3 = which of the 2x2.
  virtual void max_pool2x2(const Tensor& x, const Tensor& y, const Tensor& idx, int64_t P,
                           int64_t H, int64_t W) = 0;
  virtual void max_pool2x2_backward(const Tensor& gy, const Tensor& idx, const Tensor& gx,
                                    int64_t P, int64_t H, int64_t W) = 0;
  // Bilinear x2 on (P, H, W) planes; half_pixel: source (o + 0.5) / 2 - 0.5, else o / 2 (TF's
  // legacy ResizeBilinear).
  virtual void upsample2x(const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W,
                          bool half_pixel) = 0;
  virtual void upsample2x_backward(const Tensor& gy, const Tensor& gx, int64_t P, int64_t H,
                                   int64_t W, bool half_pixel) = 0;
  // y (P, Ho, Wo) = x (P, H, W) moved by (top, left), zeros outside; negative offsets crop
  // (the backward of a zero pad).
  virtual void pad2d(const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W,
                     int64_t Ho, int64_t Wo, int64_t top, int64_t left) = 0;
  virtual void gather_rows(const Tensor& x, const Tensor& index, const Tensor& y, int64_t M,
                           int64_t C) = 0;
  // gx[r] = sum of gy[positions[offsets[r] .. offsets[r+1])]
  virtual void gather_rows_backward(const Tensor& gy, const Tensor& offsets,
                                    const Tensor& positions, const Tensor& gx, int64_t R,
                                    int64_t C) = 0;
  // members of group g: members[offsets[g] .. offsets[g+1])
  virtual void scatter_rows(bool max, const Tensor& x, const Tensor& offsets,
                            const Tensor& members, const Tensor& y, const Tensor& argmax,
                            int64_t G, int64_t C) = 0;
  virtual void scatter_rows_backward(bool max, const Tensor& gy, const Tensor& group_of_row,
                                     const Tensor& offsets, const Tensor& argmax,
                                     const Tensor& gx, int64_t R, int64_t C) = 0;
  // scores (M, H, W) -> y (M, 2), centre (M) I32 = flat argmax.
  virtual void window_soft_argmax(const Tensor& s, const Tensor& y, const Tensor& centre,
                                  int64_t M, int64_t H, int64_t W, int64_t radius,
                                  float inv_temperature) = 0;
  virtual void window_soft_argmax_backward(const Tensor& s, const Tensor& centre,
                                           const Tensor& y, const Tensor& gy, const Tensor& gs,
                                           int64_t M, int64_t H, int64_t W, int64_t radius,
                                           float inv_temperature) = 0;
  // In place on param, m, v.
  virtual void adam(const Tensor& param, const Tensor& grad, const Tensor& m, const Tensor& v,
                    const AdamStep& step) = 0;
};

Kernels& kernels_for(const Tensor& t);
Kernels& cpu_kernels();
Kernels& vulkan_kernels();

// GEMM in the tensors' dtype: fp32 through Backend::gemm (both backends), fp64 on the CPU
// through Eigen. Operands are views (their offsets are honoured).
void gemm(const GemmDesc& desc, const Tensor& a, const Tensor& b, const Tensor& c,
          const Tensor& bias = {});

// Helpers for the ops.
Tensor empty_like(const Tensor& t);
Tensor empty_like(const Tensor& t, Shape shape, DType dtype);
Tensor zeros_like(const Tensor& t);
int normalize_axis(int axis, int rank);
void check_same_backend(const Tensor& a, const Tensor& b, const char* op);
void check_real(const Tensor& t, const char* op);

}  // namespace trafficloc::tensor::detail
