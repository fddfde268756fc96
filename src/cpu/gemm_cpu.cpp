// GEMM on the CPU with Eigen: each product (or each block of rows or columns of a big one) is
// one single-threaded Eigen product with its bias and activation epilogue; parallel_for spreads
// the blocks or the batch over the threads.
#include <algorithm>
#include <Eigen/Core>
#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/cpu/parallel_for.hpp"

namespace trafficloc::cpu {

namespace {

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const RowMat, Eigen::Unaligned, Eigen::OuterStride<>>;
using Map = Eigen::Map<RowMat, Eigen::Unaligned, Eigen::OuterStride<>>;

template <class MA, class MB, class MC>
void product(const GemmDesc& d, const MA& A, const MB& B, MC& C) {
  // beta = 0 assigns (one pass over C, like a plain Eigen product) and ignores what C held,
  // even NaN, as BLAS does.
  if (d.beta == 0.f) {
    C.noalias() = d.alpha * A * B;
    return;
  }
  if (d.beta != 1.f) C *= d.beta;
  C.noalias() += d.alpha * A * B;
}

void one_product(const GemmDesc& d, const float* a, const float* b, float* c, const float* bias) {
  const int64_t lda = d.lda_or_dense(), ldb = d.ldb_or_dense(), ldc = d.ldc_or_dense();
  Map C(c, d.M, d.N, Eigen::OuterStride<>(ldc));
  const bool dense = lda == (d.trans_a ? d.M : d.K) && ldb == (d.trans_b ? d.K : d.N) && ldc == d.N;
  if (dense && d.K > 0 && !d.trans_a && !d.trans_b && d.alpha == 1.f && d.beta == 0.f) {
    // The most common case, written exactly as a plain Eigen product.
    Eigen::Map<RowMat> Cd(c, d.M, d.N);
    Cd.noalias() = Eigen::Map<const RowMat>(a, d.M, d.K) * Eigen::Map<const RowMat>(b, d.K, d.N);
  } else if (d.K == 0) {
    if (d.beta == 0.f)
      C.setZero();
    else
      C *= d.beta;
  } else {
    ConstMap A(a, d.trans_a ? d.K : d.M, d.trans_a ? d.M : d.K, Eigen::OuterStride<>(lda));
    ConstMap B(b, d.trans_b ? d.N : d.K, d.trans_b ? d.K : d.N, Eigen::OuterStride<>(ldb));
    if (!d.trans_a && !d.trans_b)
      product(d, A, B, C);
    else if (d.trans_a && !d.trans_b)
      product(d, A.transpose(), B, C);
    else if (!d.trans_a && d.trans_b)
      product(d, A, B.transpose(), C);
    else
      product(d, A.transpose(), B.transpose(), C);
  }
  if (d.bias == BiasMode::None && d.act == Activation::None) return;
  for (int64_t m = 0; m < d.M; ++m) {
    float* row = c + m * ldc;
    const float row_bias = d.bias == BiasMode::PerRow ? bias[m] : 0.f;
    for (int64_t n = 0; n < d.N; ++n) {
      float v = row[n] + row_bias + (d.bias == BiasMode::PerColumn ? bias[n] : 0.f);
      if (d.act == Activation::ReLU)
        v = v > 0.f ? v : 0.f;
      else if (d.act == Activation::GELU)
        v = gelu_tanh(v);
      else if (d.act == Activation::HardSwish)
        v = hard_swish_value(v);
      if (d.act != Activation::None) v *= d.act_scale;
      row[n] = v;
    }
  }
}

// Below this many multiply-adds a product is not split (a block costs a B or A panel repack).
constexpr double kSplitMinMacs = 64.0 * 64 * 64 * 4;
// Blocks are at least this many rows or columns.
constexpr int64_t kMinBlock = 32;

// One product of the batch on `threads` threads: C is cut into blocks of whole rows (or of
// whole columns when it is wide), each block a product of the matching rows of op(A) (or
// columns of op(B)) with explicit leading dimensions.
void split_product(const GemmDesc& d, const float* a, const float* b, float* c, const float* bias, int threads) {
  const bool split_rows = d.M >= d.N;
  const int64_t extent = split_rows ? d.M : d.N;
  if (threads <= 1 || double(d.M) * d.N * d.K < kSplitMinMacs || extent < 2 * kMinBlock) {
    one_product(d, a, b, c, bias);
    return;
  }
  GemmDesc base = d;
  base.lda = d.lda_or_dense();
  base.ldb = d.ldb_or_dense();
  base.ldc = d.ldc_or_dense();
  base.batch = 1;
  const int64_t block = std::max<int64_t>(kMinBlock, extent / (int64_t(threads) * 4));
  parallel_for(threads, extent, block, [&](int64_t begin, int64_t end) {
    GemmDesc part = base;
    if (split_rows) {
      part.M = end - begin;
      one_product(part, a + (d.trans_a ? begin : begin * base.lda), b, c + begin * base.ldc,
                  bias && d.bias == BiasMode::PerRow ? bias + begin : bias);
    } else {
      part.N = end - begin;
      one_product(part, a, b + (d.trans_b ? begin * base.ldb : begin), c + begin,
                  bias && d.bias == BiasMode::PerColumn ? bias + begin : bias);
    }
  });
}

}  // namespace

void CpuBackend::gemm(const GemmDesc& d, const BufferSlice& a, const BufferSlice& b, const BufferSlice& c,
                      const BufferSlice& bias) {
  check_gemm_operands(d, a, b, c, bias);
  if (d.M == 0 || d.N == 0) return;

  const float* pa = data(a);
  const float* pb = data(b);
  float* pc = data(c);
  const float* pbias = d.bias != BiasMode::None ? data(bias) : nullptr;
  Eigen::setNbThreads(1);  // threads come from parallel_for, never from Eigen's OpenMP
  auto product_of = [&](int64_t i, int threads) {
    split_product(d, pa + i * d.stride_a, pb + i * d.stride_b, pc + i * d.stride_c,
                  pbias ? pbias + i * d.stride_bias : nullptr, threads);
  };
  // Small products run whole, spread across the batch; big ones are split one at a time.
  const bool parallel_batches = d.batch > 1 && double(d.M) * d.N * d.K < kSplitMinMacs * 8;
  if (parallel_batches) {
    parallel_for_each(threads_, d.batch, 1, [&](int64_t i) { product_of(i, 1); });
  } else {
    for (int64_t i = 0; i < d.batch; ++i) product_of(i, threads_);
  }
}

}  // namespace trafficloc::cpu
