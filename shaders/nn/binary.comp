#version 450
#extension GL_GOOGLE_include_directive : require
// y[i] = a[i] op b[i % nb]  (b broadcast over leading dimensions); op 0 add, 1 sub, 2 mul, 3 div
// (BinaryOp in src/tensor/kernels.hpp).
#include "nn_common.glsl"
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer A { REAL a[]; };
layout(std430, binding = 1) readonly buffer B { REAL b[]; };
layout(std430, binding = 2) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint n, nb, a_off, b_off, y_off, op; } p;
void main() {
  uint i = flat_index();
  if (i >= p.n) return;
  float av = LOAD(a[p.a_off + i]);
  float bv = LOAD(b[p.b_off + (p.nb == p.n ? i : i % p.nb)]);
  float r = p.op == 0u ? av + bv : (p.op == 1u ? av - bv : (p.op == 2u ? av * bv : av / bv));
  y[p.y_off + i] = STORE(r);
}
