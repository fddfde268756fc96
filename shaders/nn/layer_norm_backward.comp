#version 450
#extension GL_GOOGLE_include_directive : require
// LayerNorm backward. mode 0: gx per row; mode 1: ggamma, gbeta per column (sums over rows).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint MODE = 0;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) readonly buffer G { REAL gamma[]; };
layout(std430, binding = 2) readonly buffer M { REAL mean_in[]; };
layout(std430, binding = 3) readonly buffer R { REAL rstd_in[]; };
layout(std430, binding = 4) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 5) writeonly buffer GX { REAL gx[]; };
layout(std430, binding = 6) writeonly buffer GG { REAL ggamma[]; };
layout(std430, binding = 7) writeonly buffer GB { REAL gbeta[]; };
layout(push_constant) uniform P { uint rows, cols, x_off, g_off, m_off, r_off, gy_off, gx_off, gg_off, gb_off; } p;
void main() {
  uint i = flat_index();
  if (MODE == 0u) {
    if (i >= p.rows) return;
    float mu = LOAD(mean_in[p.m_off + i]), rs = LOAD(rstd_in[p.r_off + i]);
    uint xb = p.x_off + i * p.cols, gb = p.gy_off + i * p.cols;
    float a = 0.0, b = 0.0;
    for (uint c = 0u; c < p.cols; ++c) {
      float xh = (LOAD(x[xb + c]) - mu) * rs;
      float dxh = LOAD(gy[gb + c]) * LOAD(gamma[p.g_off + c]);
      a += dxh;
      b += dxh * xh;
    }
    a /= float(p.cols);
    b /= float(p.cols);
    for (uint c = 0u; c < p.cols; ++c) {
      float xh = (LOAD(x[xb + c]) - mu) * rs;
      gx[p.gx_off + i * p.cols + c] = STORE(rs * (LOAD(gy[gb + c]) * LOAD(gamma[p.g_off + c]) - a - xh * b));
    }
  } else {
    if (i >= p.cols) return;
    float sg = 0.0, sb = 0.0;
    for (uint r = 0u; r < p.rows; ++r) {
      float xh = (LOAD(x[p.x_off + r * p.cols + i]) - LOAD(mean_in[p.m_off + r])) * LOAD(rstd_in[p.r_off + r]);
      float g = LOAD(gy[p.gy_off + r * p.cols + i]);
      sg += g * xh;
      sb += g;
    }
    ggamma[p.gg_off + i] = STORE(sg);
    gbeta[p.gb_off + i] = STORE(sb);
  }
}
