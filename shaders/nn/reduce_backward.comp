#version 450
#extension GL_GOOGLE_include_directive : require
// gx (outer, n, inner) from gy (outer, inner): sum copies, mean divides by n, max routes to argmax.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint OP = 0;
layout(std430, binding = 0) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 1) readonly buffer I { int argmax[]; };
layout(std430, binding = 2) writeonly buffer GX { REAL gx[]; };
layout(push_constant) uniform P { uint outer, n, inner, gy_off, i_off, gx_off; } p;
void main() {
  uint e = flat_index();
  if (e >= p.outer * p.n * p.inner) return;
  uint i = e % p.inner, k = (e / p.inner) % p.n, o = e / (p.inner * p.n);
  uint oi = o * p.inner + i;
  float g = LOAD(gy[p.gy_off + oi]);
  float v = OP == 2u ? (argmax[p.i_off + oi] == int(k) ? g : 0.0) : (OP == 1u ? g / float(p.n) : g);
  gx[p.gx_off + e] = STORE(v);
}
