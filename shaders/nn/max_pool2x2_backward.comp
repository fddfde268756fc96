#version 450
#extension GL_GOOGLE_include_directive : require
// gx: each input pixel takes the output gradient when it was its window's maximum.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 1) readonly buffer I { int idx[]; };
layout(std430, binding = 2) writeonly buffer GX { REAL gx[]; };
layout(push_constant) uniform P { uint planes, H, W, gy_off, i_off, gx_off; } p;
void main() {
  uint Ho = p.H / 2u, Wo = p.W / 2u;
  uint e = flat_index();
  if (e >= p.planes * p.H * p.W) return;
  uint xx = e % p.W, y = (e / p.W) % p.H, pl = e / (p.W * p.H);
  uint oy = y / 2u, ox = xx / 2u;
  float v = 0.0;
  if (oy < Ho && ox < Wo) {
    uint o = (pl * Ho + oy) * Wo + ox;
    if (idx[p.i_off + o] == int((y % 2u) * 2u + xx % 2u)) v = LOAD(gy[p.gy_off + o]);
  }
  gx[p.gx_off + e] = STORE(v);
}
