#version 450
#extension GL_GOOGLE_include_directive : require
// Attention backward, step 1: s (H, Lq, Lk) holding q.k becomes p = exp(scale*s - lse).
#include "nn_common.glsl"
layout(local_size_x = 256) in;
layout(std430, binding = 0) buffer S { REAL s[]; };
layout(std430, binding = 1) readonly buffer L { REAL lse[]; };
layout(push_constant) uniform P { uint rows, Lk, s_off, l_off; float scale; } p;
void main() {
  uint i = flat_index();
  if (i >= p.rows * p.Lk) return;
  uint r = i / p.Lk;
  s[p.s_off + i] = STORE(exp(p.scale * LOAD(s[p.s_off + i]) - LOAD(lse[p.l_off + r])));
}
