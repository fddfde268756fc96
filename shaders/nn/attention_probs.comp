#version 450
#extension GL_GOOGLE_include_directive : require
// Attention backward, step 1: s (H*Lq rows, Lk) holding q.k becomes p = exp(scale*s - lse).
// x: key, workgroup y: row, so the row's lse is uniform and no index division is needed.
#include "nn_common.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer S { REAL s[]; };
layout(std430, binding = 1) readonly buffer L { REAL lse[]; };
layout(push_constant) uniform P { uint rows, Lk, s_off, l_off; float scale; } p;
void main() {
  uint j = gl_GlobalInvocationID.x, r = gl_WorkGroupID.y + gl_WorkGroupID.z * gl_NumWorkGroups.y;
  if (j >= p.Lk || r >= p.rows) return;
  uint i = p.s_off + r * p.Lk + j;
  s[i] = STORE(exp(p.scale * LOAD(s[i]) - LOAD(lse[p.l_off + r])));
}
