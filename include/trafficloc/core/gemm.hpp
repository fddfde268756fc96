#pragma once
// The GEMM kernel interface shared by every backend:
//   C[b] = act( alpha * op(A[b]) * op(B[b]) + beta * C[b] + bias[b] )
// All matrices are row-major with leading dimensions (elements between rows), stored as fp32
// or, where the backend supports it (fp16_storage), all four as fp16 with fp32 accumulation.
// op(A) is M x K, op(B) is K x N, C is M x N. With trans_a, A is stored K x M (and so on).
#include <algorithm>
#include <cstdint>
#include <string>

namespace trafficloc {

// GELU: tanh approximation; HardSwish: x * relu6(x + 3) / 6 (MobileNetV3).
enum class Activation : uint32_t { None = 0, ReLU = 1, GELU = 2, HardSwish = 3 };
enum class BiasMode : uint32_t { None = 0, PerRow = 1, PerColumn = 2 };  // bias[M] or bias[N]

struct GemmDesc {
  int64_t M = 0, N = 0, K = 0;
  bool trans_a = false, trans_b = false;
  float alpha = 1.f, beta = 0.f;
  BiasMode bias = BiasMode::None;
  Activation act = Activation::None;
  float act_scale = 1.f;  // multiplies the activation's output (unused without one)
  // Leading dimensions in elements; 0 means dense (the stored row length).
  int64_t lda = 0, ldb = 0, ldc = 0;
  // Batching: `batch` products, each operand advanced by its stride (elements) per batch.
  // A stride of 0 broadcasts that operand (e.g. shared weights).
  int64_t batch = 1;
  int64_t stride_a = 0, stride_b = 0, stride_c = 0, stride_bias = 0;
  bool fp16_storage = false;  // A, B, C and bias are fp16 (Backend::supports_f16_storage())

  std::size_t element_bytes() const { return fp16_storage ? 2 : 4; }

  int64_t lda_or_dense() const { return lda ? lda : (trans_a ? M : K); }
  int64_t ldb_or_dense() const { return ldb ? ldb : (trans_b ? K : N); }
  int64_t ldc_or_dense() const { return ldc ? ldc : N; }
  double flops() const { return 2.0 * double(M) * double(N) * double(K) * double(batch); }
  // Elements each operand must hold for all batches (for bounds checks).
  int64_t a_extent() const;
  int64_t b_extent() const;
  int64_t c_extent() const;
  int64_t bias_extent() const;
  // Throws trafficloc::Error on an inconsistent description.
  void validate() const;
};

// Hard swish x * relu6(x + 3) / 6 (MobileNetV3), the one host formula (the shaders' is
// hard_swish in shaders/common/nn_activation.glsl).
template <class T>
inline T hard_swish_value(T x) {
  return x * std::clamp(x + T(3), T(0), T(6)) / T(6);
}

// GELU with the tanh approximation, the same formula in the shaders and the CPU backend.
inline float gelu_tanh(float x) {
  const float k0 = 0.7978845608028654f, k1 = 0.044715f;
  return 0.5f * x * (1.f + __builtin_tanhf(k0 * (x + k1 * x * x * x)));
}

const char* to_string(Activation a);
const char* to_string(BiasMode b);

}  // namespace trafficloc
