#version 450
#extension GL_GOOGLE_include_directive : require
// x (outer, n, inner) -> y (outer, inner): op 0 sum, 1 mean, 2 max (+ argmax).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint OP = 0;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Y { REAL y[]; };
layout(std430, binding = 2) writeonly buffer I { int argmax[]; };
layout(push_constant) uniform P { uint outer, n, inner, x_off, y_off, i_off; } p;
void main() {
  uint oi = flat_index();
  if (oi >= p.outer * p.inner) return;
  uint o = oi / p.inner, i = oi % p.inner;
  uint base = p.x_off + o * p.n * p.inner + i;
  if (OP == 2u) {
    float best = LOAD(x[base]);
    int at = 0;
    for (uint k = 1u; k < p.n; ++k) {
      float v = LOAD(x[base + k * p.inner]);
      if (v > best) { best = v; at = int(k); }
    }
    y[p.y_off + oi] = STORE(best);
    argmax[p.i_off + oi] = at;
  } else {
    float acc = 0.0;
    for (uint k = 0u; k < p.n; ++k) acc += LOAD(x[base + k * p.inner]);
    y[p.y_off + oi] = STORE(OP == 1u ? acc / float(p.n) : acc);
  }
}
