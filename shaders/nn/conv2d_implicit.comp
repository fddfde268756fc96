#version 450
#extension GL_GOOGLE_include_directive : require
#include "storage_precision.glsl"
// conv2d (stride, padding; dilation 1) as an implicit GEMM: Y(Cout, Ho*Wo) = W(Cout, Cin*kh*kw) x
// cols(Cin*kh*kw, Ho*Wo) per image, where the im2col matrix is never stored: each B load gathers
// its four output pixels' input values. Same register-blocked body as the GEMMs; bias per output
// channel and the activation come from its epilogue. Y is written NCHW.
layout(set = 0, binding = 0) readonly buffer WIn { REAL w[]; };  // (Cout, K) row-major
layout(set = 0, binding = 1) readonly buffer XIn { REAL x[]; };  // (N, Cin, H, W)

// GEMM fields used: M = Cout, N = Ho*Wo, K4, N4, ldc = Ho*Wo, offA4 = weight offset (floats),
// offB4 = input offset (floats), strideB4 = Cin*H*W, offC/strideC, offBias (bias mode and activation: specialization constants).
#define GEMM_EXTRA_PARAMS int K, Cin, H, W, Wo, stride, pad, KH, KW;

#define A_SETUP()                                               \
  int a_row[TM];                                                \
  [[unroll]] for (int i = 0; i < TM; ++i) a_row[i] = p.offA4 + min(m0 + i, p.M - 1) * p.K;
// Weights are read as scalars; the index is the same in every lane.
float weight(int row, int k, int K) { return k < K ? LOAD(w[row + k]) : 0.0; }
#define LOAD_A(i, k4) vec4(weight(a_row[i], 4 * (k4), p.K), weight(a_row[i], 4 * (k4) + 1, p.K), \
                           weight(a_row[i], 4 * (k4) + 2, p.K), weight(a_row[i], 4 * (k4) + 3, p.K))

// Each lane owns 4*TN4 output pixels; their top-left input coordinates are computed once.
#define B_SETUP()                                                     \
  int iy0[4 * TN4], ix0[4 * TN4];                                     \
  [[unroll]] for (int j = 0; j < TN4; ++j)                            \
    [[unroll]] for (int c = 0; c < 4; ++c) {                          \
      const int n = 4 * (col_base + lanes * j) + c;                   \
      const int oy = n / p.Wo, ox = n - (n / p.Wo) * p.Wo;            \
      iy0[4 * j + c] = n < p.N ? oy * p.stride - p.pad : -(1 << 28);  \
      ix0[4 * j + c] = ox * p.stride - p.pad;                         \
    }                                                                 \
  const int x_image = p.offB4 + batch * p.strideB4;
// Row k of the im2col matrix is input channel k / (kh*kw) at tap (ky, kx).
#define B_ROW(k)                                                      \
  const bool k_valid = (k) < p.K;                                     \
  const int cin = (k) / (p.KH * p.KW);                                \
  const int tap = (k) - cin * p.KH * p.KW;                            \
  const int ky = tap / p.KW, kx = tap - (tap / p.KW) * p.KW;          \
  const int x_plane = x_image + cin * p.H * p.W;
float input_at(bool k_valid, int plane, int iy, int ix, int H, int W) {
  return k_valid && iy >= 0 && iy < H && ix >= 0 && ix < W ? LOAD(x[plane + iy * W + ix]) : 0.0;
}
#define INPUT_AT(jc) input_at(k_valid, x_plane, iy0[jc] + ky, ix0[jc] + kx, p.H, p.W)
#define LOAD_B(j) vec4(INPUT_AT(4 * (j)), INPUT_AT(4 * (j) + 1), INPUT_AT(4 * (j) + 2), INPUT_AT(4 * (j) + 3))

#include "linalg_gemm.glsl"
