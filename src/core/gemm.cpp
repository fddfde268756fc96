#include "trafficloc/core/gemm.hpp"

#include "trafficloc/core/backend.hpp"
#include "trafficloc/core/error.hpp"

namespace trafficloc {

namespace {
// Elements touched by a rows x cols row-major matrix with leading dimension ld.
int64_t extent(int64_t rows, int64_t cols, int64_t ld) { return rows == 0 ? 0 : (rows - 1) * ld + cols; }
int64_t batched(int64_t one, int64_t batch, int64_t stride) { return one + (batch - 1) * stride; }
}  // namespace

int64_t GemmDesc::a_extent() const {
  return batched(trans_a ? extent(K, M, lda_or_dense()) : extent(M, K, lda_or_dense()), batch, stride_a);
}
int64_t GemmDesc::b_extent() const {
  return batched(trans_b ? extent(N, K, ldb_or_dense()) : extent(K, N, ldb_or_dense()), batch, stride_b);
}
int64_t GemmDesc::c_extent() const { return batched(extent(M, N, ldc_or_dense()), batch, stride_c); }
int64_t GemmDesc::bias_extent() const {
  if (bias == BiasMode::None) return 0;
  return batched(bias == BiasMode::PerRow ? M : N, batch, stride_bias);
}

void GemmDesc::validate() const {
  TL_CHECK(M >= 0 && N >= 0 && K >= 0, "gemm: negative shape M=" << M << " N=" << N << " K=" << K);
  TL_CHECK(batch >= 1, "gemm: batch must be >= 1, got " << batch);
  TL_CHECK(lda_or_dense() >= (trans_a ? M : K), "gemm: lda " << lda_or_dense() << " too small");
  TL_CHECK(ldb_or_dense() >= (trans_b ? K : N), "gemm: ldb " << ldb_or_dense() << " too small");
  TL_CHECK(ldc_or_dense() >= N, "gemm: ldc " << ldc_or_dense() << " too small");
  TL_CHECK(stride_a >= 0 && stride_b >= 0 && stride_c >= 0 && stride_bias >= 0,
           "gemm: negative batch stride");
  TL_CHECK(batch == 1 || stride_c >= extent(M, N, ldc_or_dense()) || M * N == 0,
           "gemm: batches of C overlap (stride_c " << stride_c << ")");
}

void check_gemm_operands(const GemmDesc& d, const BufferSlice& a, const BufferSlice& b, const BufferSlice& c,
                         const BufferSlice& bias) {
  d.validate();
  TL_CHECK(a && b && c, "gemm: A, B and C must be given");
  TL_CHECK(d.bias == BiasMode::None || bias, "gemm: a bias mode is set but no bias buffer given");
  TL_CHECK(!d.fp16_storage || a.buffer->backend().supports_f16_storage(),
           "gemm: fp16 operands on a backend without fp16 storage (" << a.buffer->backend().name() << ")");
  const std::size_t e = d.element_bytes();
  auto fits = [e](const BufferSlice& s, int64_t elems, const char* what) {
    TL_CHECK(s.offset % e == 0, "gemm: operand " << what << " offset " << s.offset << " is not element-aligned");
    TL_CHECK(s.offset + std::size_t(elems) * e <= s.buffer->size_bytes(),
             "gemm: operand " << what << " needs " << elems << " elements past offset " << s.offset
                              << " but its buffer has " << s.buffer->size_bytes() << " bytes");
  };
  fits(a, d.a_extent(), "A");
  fits(b, d.b_extent(), "B");
  fits(c, d.c_extent(), "C");
  if (d.bias != BiasMode::None) fits(bias, d.bias_extent(), "bias");
}

const char* to_string(Activation a) {
  switch (a) {
    case Activation::None: return "none";
    case Activation::ReLU: return "relu";
    case Activation::GELU: return "gelu";
    case Activation::HardSwish: return "hard_swish";
  }
  return "?";
}

const char* to_string(BiasMode b) {
  switch (b) {
    case BiasMode::None: return "none";
    case BiasMode::PerRow: return "row";
    case BiasMode::PerColumn: return "column";
  }
  return "?";
}

}  // namespace trafficloc
