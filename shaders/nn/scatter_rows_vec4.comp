#version 450
#extension GL_GOOGLE_include_directive : require
// scatter_rows.comp four channels at a time (vec4 loads and stores), for rows whose length and
// offsets are multiples of 4 (see binary_vec4.comp for why).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint IS_MAX = 0;
layout(std430, binding = 0) readonly buffer X { REAL4 x[]; };
layout(std430, binding = 1) readonly buffer Off { int offsets[]; };
layout(std430, binding = 2) readonly buffer Mem { int members[]; };
layout(std430, binding = 3) writeonly buffer Y { REAL4 y[]; };
layout(std430, binding = 4) writeonly buffer A { ivec4 argmax[]; };
layout(push_constant) uniform P { uint G, C4, x_off4, o_off, m_off, y_off4, a_off4; } p;
void main() {
  uint e = flat_index();
  if (e >= p.G * p.C4) return;
  uint g = e / p.C4, c = e % p.C4;
  int b = offsets[p.o_off + g], en = offsets[p.o_off + g + 1u];
  if (IS_MAX != 0u) {
    vec4 best = vec4(0.0);
    ivec4 at = ivec4(-1);
    for (int k = b; k < en; ++k) {
      int r = members[p.m_off + uint(k)];
      vec4 v = LOAD4(x[p.x_off4 + uint(r) * p.C4 + c]);
      bvec4 take = bvec4(at.x < 0 || v.x > best.x, at.y < 0 || v.y > best.y, at.z < 0 || v.z > best.z,
                         at.w < 0 || v.w > best.w);
      best = mix(best, v, take);
      at = ivec4(take.x ? r : at.x, take.y ? r : at.y, take.z ? r : at.z, take.w ? r : at.w);
    }
    y[p.y_off4 + e] = STORE4(best);
    argmax[p.a_off4 + e] = at;
  } else {
    vec4 acc = vec4(0.0);
    for (int k = b; k < en; ++k) acc += LOAD4(x[p.x_off4 + uint(members[p.m_off + uint(k)]) * p.C4 + c]);
    y[p.y_off4 + e] = STORE4(en > b ? acc / float(en - b) : vec4(0.0));
  }
}
