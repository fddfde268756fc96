#version 450
#extension GL_GOOGLE_include_directive : require
// LayerNorm over each row with affine gamma/beta; saves mean and 1/std for the backward.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) readonly buffer G { REAL gamma[]; };
layout(std430, binding = 2) readonly buffer B { REAL beta[]; };
layout(std430, binding = 3) writeonly buffer Y { REAL y[]; };
layout(std430, binding = 4) writeonly buffer M { REAL mean_out[]; };
layout(std430, binding = 5) writeonly buffer R { REAL rstd_out[]; };
layout(push_constant) uniform P { uint rows, cols, x_off, g_off, b_off, y_off, m_off, r_off; float eps; } p;
void main() {
  uint r = flat_index();
  if (r >= p.rows) return;
  uint xb = p.x_off + r * p.cols;
  float mu = 0.0;
  for (uint c = 0u; c < p.cols; ++c) mu += LOAD(x[xb + c]);
  mu /= float(p.cols);
  float var = 0.0;
  for (uint c = 0u; c < p.cols; ++c) { float d = LOAD(x[xb + c]) - mu; var += d * d; }
  var /= float(p.cols);
  float rs = inversesqrt(var + p.eps);
  mean_out[p.m_off + r] = STORE(mu);
  rstd_out[p.r_off + r] = STORE(rs);
  for (uint c = 0u; c < p.cols; ++c)
    y[p.y_off + r * p.cols + c] = STORE((LOAD(x[xb + c]) - mu) * rs * LOAD(gamma[p.g_off + c]) + LOAD(beta[p.b_off + c]));
}
