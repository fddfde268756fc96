#version 450
#extension GL_GOOGLE_include_directive : require
// gx = (gy - y <gy, y>) / norm, or gy / eps where the norm was clamped (|y| < 1).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer Y { REAL y[]; };
layout(std430, binding = 1) readonly buffer N { REAL norm_in[]; };
layout(std430, binding = 2) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 3) writeonly buffer GX { REAL gx[]; };
layout(push_constant) uniform P { uint outer, n, inner, y_off, n_off, gy_off, gx_off; } p;
void main() {
  uint oi = flat_index();
  if (oi >= p.outer * p.inner) return;
  uint o = oi / p.inner, i = oi % p.inner;
  uint base = o * p.n * p.inner + i;
  float dot = 0.0, ss = 0.0;
  for (uint k = 0u; k < p.n; ++k) {
    float yv = LOAD(y[p.y_off + base + k * p.inner]);
    dot += LOAD(gy[p.gy_off + base + k * p.inner]) * yv;
    ss += yv * yv;
  }
  bool clamped = ss < 0.999;
  float nr = LOAD(norm_in[p.n_off + oi]);
  for (uint k = 0u; k < p.n; ++k) {
    uint e = base + k * p.inner;
    float g = LOAD(gy[p.gy_off + e]);
    gx[p.gx_off + e] = STORE(clamped ? g / nr : (g - LOAD(y[p.y_off + e]) * dot) / nr);
  }
}
