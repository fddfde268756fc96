#version 450
#extension GL_GOOGLE_include_directive : require
// gx[r, c] from its group's gradient: max routes to the arg-max row, mean divides by the size.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint IS_MAX = 0;
layout(std430, binding = 0) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 1) readonly buffer Grp { int group_of_row[]; };
layout(std430, binding = 2) readonly buffer Off { int offsets[]; };
layout(std430, binding = 3) readonly buffer A { int argmax[]; };
layout(std430, binding = 4) writeonly buffer GX { REAL gx[]; };
layout(push_constant) uniform P { uint R, C, gy_off, g_off, o_off, a_off, gx_off; } p;
void main() {
  uint e = flat_index();
  if (e >= p.R * p.C) return;
  uint r = e / p.C, c = e % p.C;
  int g = group_of_row[p.g_off + r];
  float v = 0.0;
  if (g >= 0) {
    uint ge = uint(g) * p.C + c;
    if (IS_MAX != 0u) v = argmax[p.a_off + ge] == int(r) ? LOAD(gy[p.gy_off + ge]) : 0.0;
    else v = LOAD(gy[p.gy_off + ge]) / float(offsets[p.o_off + uint(g) + 1u] - offsets[p.o_off + uint(g)]);
  }
  gx[p.gx_off + e] = STORE(v);
}
