#version 450
#extension GL_GOOGLE_include_directive : require
// x (outer, n, inner) -> y (outer, inner) over the elements whose mask is nonzero; mask
// (outer, n, inner), or (outer, n) broadcast over inner when mask_broadcast. op 0 sum, 1 mean,
// 2 max. aux = count of kept elements (sum, mean) or the argmax (max, first on ties, -1 when
// nothing is kept). Nothing kept gives 0.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint OP = 0;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) readonly buffer M { int mask[]; };
layout(std430, binding = 2) writeonly buffer Y { REAL y[]; };
layout(std430, binding = 3) writeonly buffer A { int aux[]; };
layout(push_constant) uniform P { uint outer, n, inner, x_off, m_off, y_off, a_off, mask_broadcast; } p;
void main() {
  uint oi = flat_index();
  if (oi >= p.outer * p.inner) return;
  uint o = oi / p.inner, i = oi % p.inner;
  uint base = o * p.n * p.inner + i;
  uint mbase = p.mask_broadcast != 0u ? o * p.n : base;
  uint mstep = p.mask_broadcast != 0u ? 1u : p.inner;
  float acc = 0.0;
  int count = 0, at = -1;
  for (uint k = 0u; k < p.n; ++k) {
    if (mask[p.m_off + mbase + k * mstep] == 0) continue;
    float v = LOAD(x[p.x_off + base + k * p.inner]);
    if (OP == 2u) {
      if (at < 0 || v > acc) { acc = v; at = int(k); }
    } else {
      acc += v;
      ++count;
    }
  }
  if (OP == 1u && count > 0) acc /= float(count);
  y[p.y_off + oi] = STORE(acc);
  aux[p.a_off + oi] = OP == 2u ? at : count;
}
