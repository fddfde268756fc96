#version 450
#extension GL_GOOGLE_include_directive : require
// gx (outer, n, inner) from gy (outer, inner) of masked_reduce: kept elements get gy (sum) or
// gy / count (mean), the argmax gets gy (max); every other element 0.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint OP = 0;
layout(std430, binding = 0) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 1) readonly buffer M { int mask[]; };
layout(std430, binding = 2) readonly buffer A { int aux[]; };
layout(std430, binding = 3) writeonly buffer GX { REAL gx[]; };
layout(push_constant) uniform P { uint outer, n, inner, gy_off, m_off, a_off, gx_off, mask_broadcast; } p;
void main() {
  uint e = flat_index();
  if (e >= p.outer * p.n * p.inner) return;
  uint i = e % p.inner, k = (e / p.inner) % p.n, o = e / (p.inner * p.n);
  uint oi = o * p.inner + i;
  float g = LOAD(gy[p.gy_off + oi]);
  int a = aux[p.a_off + oi];
  float v;
  if (OP == 2u) {
    v = a == int(k) ? g : 0.0;
  } else {
    bool kept = mask[p.m_off + (p.mask_broadcast != 0u ? o * p.n + k : e)] != 0;
    v = kept ? (OP == 1u ? g / float(a) : g) : 0.0;
  }
  gx[p.gx_off + e] = STORE(v);
}
