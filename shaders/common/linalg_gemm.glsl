// Register-blocked GEMM body shared by the texel-buffer and storage-buffer GEMMs and the
// implicit-GEMM convolution. The including shader says how operands are read:
//   A_SETUP()      declarations made once per invocation before the K loop (sees m0, batch)
//   LOAD_A(i, k4)  vec4: k = 4*k4 .. 4*k4+3 of row m0 + i
//   B_SETUP()      declarations made once per invocation (sees col_base, lanes, batch)
//   B_ROW(k)       declarations made once per k, before the TN4 loads of that row
//   LOAD_B(j)      vec4: columns 4*(col_base + lanes*j) .. +3 of row k
//   GEMM_EXTRA_PARAMS  optional extra push-constant fields after the GEMM ones
//
// Operands are "packed": A as rows of K4 texels (each texel = 4 consecutive k of one row m),
// B as rows of N4 texels (each texel = 4 consecutive n of one row k), rows padded with zeros.
// Each invocation computes TM rows x TN4 texels (4*TN4 columns) of C. The lanes of a workgroup
// run along N and lane l owns texel columns base + l + LANES*j, so the A addresses are the same
// for every lane (llvmpipe keeps them scalar) and each j reads LANES consecutive B texels.
#extension GL_EXT_control_flow_attributes : enable
#include "storage_precision.glsl"
#include "nn_activation.glsl"

layout(local_size_x_id = 0, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 1) const int TM = 8;
layout(constant_id = 2) const int TN4 = 4;
layout(constant_id = 3) const int KU = 1;  // k4 steps per loop iteration
// Multiplies the activation's output (GemmDesc::act_scale: TF.js's hard swish constant); a
// specialization constant, so the usual 1 costs nothing.
layout(constant_id = 4) const float ACT_SCALE = 1.0;
// The epilogue's choices are specialization constants too: a CPU device (lavapipe) would run
// every side of a branch on a push constant for every output, the tanh of GELU included.
layout(constant_id = 5) const int ACT = 0;         // 0 none, 1 ReLU, 2 GELU (tanh), 3 hard swish
layout(constant_id = 6) const int BIAS_MODE = 0;   // 0 none, 1 per row, 2 per column
layout(constant_id = 7) const bool ACCUMULATE = false;  // beta != 0: C is read

layout(set = 0, binding = 2) buffer COut { REAL C[]; };
layout(set = 0, binding = 3) readonly buffer BiasIn { REAL bias[]; };

layout(push_constant) uniform Params {
  int M, N, K4, N4;
  int lda4, ldb4, ldc;
  int offA4, offB4, offC, offBias;
  int strideA4, strideB4, strideC, strideBias;
  float alpha, beta;  // beta is read only with ACCUMULATE
#ifdef GEMM_EXTRA_PARAMS
  GEMM_EXTRA_PARAMS
#endif
} p;

float activate(float x) {
  if (ACT == 1) return ACT_SCALE * max(x, 0.0);
  if (ACT == 2) return ACT_SCALE * 0.5 * x * (1.0 + tanh(0.7978845608028654 * (x + 0.044715 * x * x * x)));
  if (ACT == 3) return ACT_SCALE * hard_swish(x);
  return x;
}

void main() {
  const int lanes = int(gl_WorkGroupSize.x);
  const int lane = int(gl_LocalInvocationID.x);
  const int col_base = int(gl_WorkGroupID.x) * lanes * TN4 + lane;
  const int m0 = int(gl_WorkGroupID.y) * TM;
  const int batch = int(gl_WorkGroupID.z);

  A_SETUP()
  B_SETUP()

  vec4 acc[TM][TN4];
  [[unroll]] for (int i = 0; i < TM; ++i)
    [[unroll]] for (int j = 0; j < TN4; ++j) acc[i][j] = vec4(0.0);

  int k4 = 0;
  for (; k4 + KU <= p.K4; k4 += KU) {
    [[unroll]] for (int u = 0; u < KU; ++u) {
      vec4 a[TM];
      [[unroll]] for (int i = 0; i < TM; ++i) a[i] = LOAD_A(i, k4 + u);
      [[unroll]] for (int kk = 0; kk < 4; ++kk) {
        const int k = 4 * (k4 + u) + kk;
        B_ROW(k)
        vec4 b[TN4];
        [[unroll]] for (int j = 0; j < TN4; ++j) b[j] = LOAD_B(j);
        [[unroll]] for (int i = 0; i < TM; ++i)
          [[unroll]] for (int j = 0; j < TN4; ++j) acc[i][j] = fma(vec4(a[i][kk]), b[j], acc[i][j]);
      }
    }
  }
  for (; k4 < p.K4; ++k4) {
    vec4 a[TM];
    [[unroll]] for (int i = 0; i < TM; ++i) a[i] = LOAD_A(i, k4);
    [[unroll]] for (int kk = 0; kk < 4; ++kk) {
      const int k = 4 * k4 + kk;
      B_ROW(k)
      vec4 b[TN4];
      [[unroll]] for (int j = 0; j < TN4; ++j) b[j] = LOAD_B(j);
      [[unroll]] for (int i = 0; i < TM; ++i)
        [[unroll]] for (int j = 0; j < TN4; ++j) acc[i][j] = fma(vec4(a[i][kk]), b[j], acc[i][j]);
    }
  }

  const int c_base = p.offC + batch * p.strideC;
  const int bias_base = p.offBias + batch * p.strideBias;
  [[unroll]] for (int i = 0; i < TM; ++i) {
    const int m = m0 + i;
    if (m >= p.M) break;
    [[unroll]] for (int j = 0; j < TN4; ++j) {
      const int n0 = 4 * (col_base + lanes * j);
      [[unroll]] for (int c = 0; c < 4; ++c) {
        const int n = n0 + c;
        if (n >= p.N) break;
        const int idx = c_base + m * p.ldc + n;
        float v = p.alpha * acc[i][j][c];
        if (ACCUMULATE) v += p.beta * LOAD(C[idx]);
        if (BIAS_MODE == 1) v += LOAD(bias[bias_base + m]);
        else if (BIAS_MODE == 2) v += LOAD(bias[bias_base + n]);
        C[idx] = STORE(activate(v));
      }
    }
  }
}
