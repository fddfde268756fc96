#version 450
#extension GL_GOOGLE_include_directive : require
// Bilinear x2, edges clamped: half-pixel centres (align_corners = false) or TF's legacy
// source = o / 2 (half_pixel = 0).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint planes, H, W, x_off, y_off, half_pixel; } p;
void source(uint o, uint n, out uint i0, out uint i1, out float w1) {
  float s = p.half_pixel != 0u ? max((float(o) + 0.5) * 0.5 - 0.5, 0.0) : float(o) * 0.5;
  i0 = min(uint(s), n - 1u);
  i1 = min(i0 + 1u, n - 1u);
  w1 = s - float(i0);
}
void main() {
  uint Ho = 2u * p.H, Wo = 2u * p.W;
  uint e = flat_index();
  if (e >= p.planes * Ho * Wo) return;
  uint ox = e % Wo, oy = (e / Wo) % Ho, pl = e / (Wo * Ho);
  uint y0, y1, x0, x1;
  float wy, wx;
  source(oy, p.H, y0, y1, wy);
  source(ox, p.W, x0, x1, wx);
  uint b = p.x_off + pl * p.H * p.W;
  float top = LOAD(x[b + y0 * p.W + x0]) * (1.0 - wx) + LOAD(x[b + y0 * p.W + x1]) * wx;
  float bot = LOAD(x[b + y1 * p.W + x0]) * (1.0 - wx) + LOAD(x[b + y1 * p.W + x1]) * wx;
  y[p.y_off + e] = STORE(top * (1.0 - wy) + bot * wy);
}
