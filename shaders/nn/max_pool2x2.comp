#version 450
#extension GL_GOOGLE_include_directive : require
// 2x2 max-pool, stride 2, over planes (P, H, W); idx = position (0..3) of the maximum.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Y { REAL y[]; };
layout(std430, binding = 2) writeonly buffer I { int idx[]; };
layout(push_constant) uniform P { uint planes, H, W, x_off, y_off, i_off; } p;
void main() {
  uint Ho = p.H / 2u, Wo = p.W / 2u;
  uint e = flat_index();
  if (e >= p.planes * Ho * Wo) return;
  uint ox = e % Wo, oy = (e / Wo) % Ho, pl = e / (Wo * Ho);
  float best = -3.4e38;
  int at = 0;
  for (int q = 0; q < 4; ++q) {
    float v = LOAD(x[p.x_off + (pl * p.H + 2u * oy + uint(q / 2)) * p.W + 2u * ox + uint(q % 2)]);
    if (v > best) { best = v; at = q; }
  }
  y[p.y_off + e] = STORE(best);
  idx[p.i_off + e] = at;
}
