#version 450
#extension GL_GOOGLE_include_directive : require
// Backward of the bilinear x2: each input pixel gathers from the output pixels within 2 of
// twice its position, with the forward's weights.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 1) writeonly buffer GX { REAL gx[]; };
layout(push_constant) uniform P { uint planes, H, W, gy_off, gx_off, half_pixel; } p;
void source(uint o, uint n, out uint i0, out uint i1, out float w1) {
  float s = p.half_pixel != 0u ? max((float(o) + 0.5) * 0.5 - 0.5, 0.0) : float(o) * 0.5;
  i0 = min(uint(s), n - 1u);
  i1 = min(i0 + 1u, n - 1u);
  w1 = s - float(i0);
}
void main() {
  uint Ho = 2u * p.H, Wo = 2u * p.W;
  uint e = flat_index();
  if (e >= p.planes * p.H * p.W) return;
  uint xx = e % p.W, y = (e / p.W) % p.H, pl = e / (p.W * p.H);
  float acc = 0.0;
  for (uint oy = (2u * y >= 2u ? 2u * y - 2u : 0u); oy <= min(Ho - 1u, 2u * y + 2u); ++oy) {
    uint y0, y1;
    float wy;
    source(oy, p.H, y0, y1, wy);
    float fy = (y0 == y ? 1.0 - wy : 0.0) + (y1 == y ? wy : 0.0);
    if (fy == 0.0) continue;
    for (uint ox = (2u * xx >= 2u ? 2u * xx - 2u : 0u); ox <= min(Wo - 1u, 2u * xx + 2u); ++ox) {
      uint x0, x1;
      float wx;
      source(ox, p.W, x0, x1, wx);
      float fx = (x0 == xx ? 1.0 - wx : 0.0) + (x1 == xx ? wx : 0.0);
      if (fx == 0.0) continue;
      acc += fy * fx * LOAD(gy[p.gy_off + (pl * Ho + oy) * Wo + ox]);
    }
  }
  gx[p.gx_off + e] = STORE(acc);
}
