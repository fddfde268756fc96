#version 450
#extension GL_GOOGLE_include_directive : require
// y = x / max(|x|, eps) along the middle axis of (outer, n, inner); saves the clamped norm.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Y { REAL y[]; };
layout(std430, binding = 2) writeonly buffer N { REAL norm_out[]; };
layout(push_constant) uniform P { uint outer, n, inner, x_off, y_off, n_off; float eps; } p;
void main() {
  uint oi = flat_index();
  if (oi >= p.outer * p.inner) return;
  uint o = oi / p.inner, i = oi % p.inner;
  uint base = o * p.n * p.inner + i;
  float ss = 0.0;
  for (uint k = 0u; k < p.n; ++k) { float v = LOAD(x[p.x_off + base + k * p.inner]); ss += v * v; }
  float nr = max(sqrt(ss), p.eps);
  norm_out[p.n_off + oi] = STORE(nr);
  for (uint k = 0u; k < p.n; ++k) y[p.y_off + base + k * p.inner] = STORE(LOAD(x[p.x_off + base + k * p.inner]) / nr);
}
