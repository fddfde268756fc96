#version 450
#extension GL_GOOGLE_include_directive : require
// binary.comp four elements at a time (vec4 loads and stores), for tensors whose sizes and
// offsets are multiples of 4: on CPU devices (lavapipe) every buffer access is bounds-checked
// and gathered per lane, so fewer, wider accesses move the same bytes in less time.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(constant_id = 0) const uint OP = 0;
layout(constant_id = 1) const bool BROADCAST = false;
layout(std430, binding = 0) readonly buffer A { REAL4 a[]; };
layout(std430, binding = 1) readonly buffer B { REAL4 b[]; };
layout(std430, binding = 2) writeonly buffer Y { REAL4 y[]; };
layout(push_constant) uniform P { uint n4, nb4, a_off4, b_off4, y_off4; } p;
void main() {
  uint i = flat_index();
  if (i >= p.n4) return;
  vec4 av = LOAD4(a[p.a_off4 + i]);
  vec4 bv = LOAD4(b[p.b_off4 + (BROADCAST ? i % p.nb4 : i)]);
  vec4 r = OP == 0u ? av + bv : (OP == 1u ? av - bv : (OP == 2u ? av * bv : av / bv));
  y[p.y_off4 + i] = STORE4(r);
}
