#pragma once
// The CPU implementation of the kernels: templated C++ (fp32 and fp64), OpenMP over rows.
#include "../kernels.hpp"

namespace trafficloc::tensor::cpu {

using detail::AdamStep;
using detail::BinaryOp;
using detail::ReduceOp;
using detail::UnaryOp;

class CpuKernels final : public detail::Kernels {
 public:
  void fill(const Tensor& y, double value) override;
  void copy2d(const Tensor& src, int64_t src_ld, const Tensor& dst, int64_t dst_ld, int64_t rows, int64_t cols) override;
  void unary(UnaryOp op, float alpha, const Tensor& x, const Tensor& y) override;
  void unary_backward(UnaryOp op, float alpha, const Tensor& x, const Tensor& gy, const Tensor& gx) override;
  void binary(BinaryOp op, const Tensor& a, const Tensor& b, const Tensor& y) override;
  void reduce(ReduceOp op, const Tensor& x, int64_t outer, int64_t n, int64_t inner, const Tensor& y, const Tensor& argmax) override;
  void reduce_backward(ReduceOp op, const Tensor& gy, const Tensor& argmax, int64_t outer, int64_t n, int64_t inner, const Tensor& gx) override;
  void softmax(bool log, const Tensor& x, const Tensor& y, int64_t rows, int64_t cols) override;
  void softmax_backward(bool log, const Tensor& y, const Tensor& gy, const Tensor& gx, int64_t rows, int64_t cols) override;
  void layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, float eps, const Tensor& y, const Tensor& mean, const Tensor& rstd, int64_t rows, int64_t cols) override;
  void layer_norm_backward(const Tensor& x, const Tensor& gamma, const Tensor& mean, const Tensor& rstd, const Tensor& gy, const Tensor& gx, const Tensor& ggamma, const Tensor& gbeta, int64_t rows, int64_t cols) override;
  void l2_normalize(const Tensor& x, const Tensor& y, const Tensor& norm, int64_t outer, int64_t n, int64_t inner, float eps) override;
  void l2_normalize_backward(const Tensor& y, const Tensor& norm, const Tensor& gy, const Tensor& gx, int64_t outer, int64_t n, int64_t inner) override;
  void attention_forward(const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& o, const Tensor& lse, int64_t B, int64_t Lq, int64_t Lk, int64_t H, int64_t D, float scale) override;
  void attention_probs(const Tensor& s, const Tensor& lse, int64_t H, int64_t Lq, int64_t Lk, float scale) override;
  void attention_dscores(const Tensor& p, const Tensor& dp, const Tensor& o, const Tensor& go, int64_t H, int64_t Lq, int64_t Lk, int64_t D, float scale) override;
  bool attention_backward(const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& o, const Tensor& lse, const Tensor& go, const Tensor& glogits, const std::vector<int>& head_to_logit, const Tensor& gq, const Tensor& gk, const Tensor& gv, int64_t B, int64_t Lq, int64_t Lk, int64_t H, int64_t D, float scale) override;
  void im2col(const Tensor& x, const Tensor& cols, const ConvGeom& g) override;
  void col2im(const Tensor& cols, const Tensor& x, const ConvGeom& g) override;
  void depthwise_conv(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, const ConvGeom& g) override;
  void depthwise_conv_backward(const Tensor& x, const Tensor& w, const Tensor& gy, const Tensor& gx, const Tensor& gw, const ConvGeom& g) override;
  void max_pool2x2(const Tensor& x, const Tensor& y, const Tensor& idx, int64_t P, int64_t H, int64_t W) override;
  void max_pool2x2_backward(const Tensor& gy, const Tensor& idx, const Tensor& gx, int64_t P, int64_t H, int64_t W) override;
  void upsample2x(const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W, bool half_pixel) override;
  void upsample2x_backward(const Tensor& gy, const Tensor& gx, int64_t P, int64_t H, int64_t W, bool half_pixel) override;
  void pad2d(const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W, int64_t Ho, int64_t Wo, int64_t top, int64_t left) override;
  void gather_rows(const Tensor& x, const Tensor& index, const Tensor& y, int64_t M, int64_t C) override;
  void gather_rows_backward(const Tensor& gy, const Tensor& offsets, const Tensor& positions, const Tensor& gx, int64_t R, int64_t C) override;
  void scatter_rows(bool max, const Tensor& x, const Tensor& offsets, const Tensor& members, const Tensor& y, const Tensor& argmax, int64_t G, int64_t C) override;
  void scatter_rows_backward(bool max, const Tensor& gy, const Tensor& group_of_row, const Tensor& offsets, const Tensor& argmax, const Tensor& gx, int64_t R, int64_t C) override;
  void window_soft_argmax(const Tensor& s, const Tensor& y, const Tensor& centre, int64_t M, int64_t H, int64_t W, int64_t radius, float inv_temperature) override;
  void window_soft_argmax_backward(const Tensor& s, const Tensor& centre, const Tensor& y, const Tensor& gy, const Tensor& gs, int64_t M, int64_t H, int64_t W, int64_t radius, float inv_temperature) override;
  void adam(const Tensor& param, const Tensor& grad, const Tensor& m, const Tensor& v, const AdamStep& step) override;
};

}  // namespace trafficloc::tensor::cpu
