#version 450
#extension GL_GOOGLE_include_directive : require
// y (planes, Ho, Wo) = x (planes, H, W) moved by (top, left), zeros outside: a zero pad, or with
// negative offsets the crop that is its backward.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint planes, H, W, Ho, Wo; int top, left; uint x_off, y_off; } p;
void main() {
  uint e = flat_index();
  if (e >= p.planes * p.Ho * p.Wo) return;
  uint ox = e % p.Wo, oy = (e / p.Wo) % p.Ho, pl = e / (p.Wo * p.Ho);
  int iy = int(oy) - p.top, ix = int(ox) - p.left;
  float v = 0.0;
  if (iy >= 0 && iy < int(p.H) && ix >= 0 && ix < int(p.W))
    v = LOAD(x[p.x_off + (pl * p.H + uint(iy)) * p.W + uint(ix)]);
  y[p.y_off + e] = STORE(v);
}
