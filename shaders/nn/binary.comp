#version 450
#extension GL_GOOGLE_include_directive : require
// y[i] = a[i] op b[i % nb]  (b broadcast over leading dimensions); op 0 add, 1 sub, 2 mul, 3 div
// (BinaryOp in src/tensor/kernels.hpp). The op and whether b is broadcast are specialization
// constants: CPU devices (lavapipe) run every side of a branch on a push constant, and an
// integer modulo per element costs more there than the memory traffic.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(constant_id = 0) const uint OP = 0;
layout(constant_id = 1) const bool BROADCAST = false;
layout(std430, binding = 0) readonly buffer A { REAL a[]; };
layout(std430, binding = 1) readonly buffer B { REAL b[]; };
layout(std430, binding = 2) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint n, nb, a_off, b_off, y_off; } p;
void main() {
  uint i = flat_index();
  if (i >= p.n) return;
  float av = LOAD(a[p.a_off + i]);
  float bv = LOAD(b[p.b_off + (BROADCAST ? i % p.nb : i)]);
  float r = OP == 0u ? av + bv : (OP == 1u ? av - bv : (OP == 2u ? av * bv : av / bv));
  y[p.y_off + i] = STORE(r);
}
