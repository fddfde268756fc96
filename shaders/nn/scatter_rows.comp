#version 450
#extension GL_GOOGLE_include_directive : require
// y[g, c] = max (is_max = 1) or mean of x[r, c] over the members r of group g; empty groups 0.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint IS_MAX = 0;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) readonly buffer Off { int offsets[]; };
layout(std430, binding = 2) readonly buffer Mem { int members[]; };
layout(std430, binding = 3) writeonly buffer Y { REAL y[]; };
layout(std430, binding = 4) writeonly buffer A { int argmax[]; };
layout(push_constant) uniform P { uint G, C, x_off, o_off, m_off, y_off, a_off; } p;
void main() {
  uint e = flat_index();
  if (e >= p.G * p.C) return;
  uint g = e / p.C, c = e % p.C;
  int b = offsets[p.o_off + g], en = offsets[p.o_off + g + 1u];
  if (IS_MAX != 0u) {
    float best = 0.0;
    int at = -1;
    for (int k = b; k < en; ++k) {
      int r = members[p.m_off + uint(k)];
      float v = LOAD(x[p.x_off + uint(r) * p.C + c]);
      if (at < 0 || v > best) { best = v; at = r; }
    }
    y[p.y_off + e] = STORE(best);
    argmax[p.a_off + e] = at;
  } else {
    float acc = 0.0;
    for (int k = b; k < en; ++k) acc += LOAD(x[p.x_off + uint(members[p.m_off + uint(k)]) * p.C + c]);
    y[p.y_off + e] = STORE(en > b ? acc / float(en - b) : 0.0);
  }
}
