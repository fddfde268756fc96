#include "gemm_f64.hpp"

#include <algorithm>
#include <Eigen/Core>

#include "host_ptr.hpp"

namespace trafficloc::tensor::cpu {

void gemm_f64(const GemmDesc& d, const Tensor& a, const Tensor& b, const Tensor& c, const Tensor& bias) {
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Map = Eigen::Map<Mat, 0, Eigen::OuterStride<>>;
  using CMap = Eigen::Map<const Mat, 0, Eigen::OuterStride<>>;
  const double* pa = ptr<double>(a);
  const double* pb = ptr<double>(b);
  double* pc = ptr<double>(c);
  const double* pbias = ptr<double>(bias);
  for (int64_t i = 0; i < d.batch; ++i) {
    CMap A(pa + i * d.stride_a, d.trans_a ? d.K : d.M, d.trans_a ? d.M : d.K, Eigen::OuterStride<>(d.lda_or_dense()));
    CMap B(pb + i * d.stride_b, d.trans_b ? d.N : d.K, d.trans_b ? d.K : d.N, Eigen::OuterStride<>(d.ldb_or_dense()));
    Map C(pc + i * d.stride_c, d.M, d.N, Eigen::OuterStride<>(d.ldc_or_dense()));
    Mat prod;
    if (d.trans_a && d.trans_b)
      prod = A.transpose() * B.transpose();
    else if (d.trans_a)
      prod = A.transpose() * B;
    else if (d.trans_b)
      prod = A * B.transpose();
    else
      prod = A * B;
    prod *= double(d.alpha);
    if (d.beta != 0.f) prod += double(d.beta) * C;
    if (d.bias == BiasMode::PerRow) {
      for (int64_t r = 0; r < d.M; ++r) prod.row(r).array() += pbias[i * d.stride_bias + r];
    } else if (d.bias == BiasMode::PerColumn) {
      for (int64_t col = 0; col < d.N; ++col) prod.col(col).array() += pbias[i * d.stride_bias + col];
    }
    if (d.act == Activation::ReLU) prod = prod.cwiseMax(0.0);
    if (d.act == Activation::HardSwish)
      prod = prod.unaryExpr([](double x) { return hard_swish_value(x); });
    if (d.act != Activation::None) prod *= double(d.act_scale);
    if (d.act == Activation::GELU) {
      prod = prod.unaryExpr(
          [](double x) { return 0.5 * x * (1.0 + std::tanh(0.7978845608028654 * (x + 0.044715 * x * x * x))); });
    }
    C = prod;
  }
}

}  // namespace trafficloc::tensor::cpu
