#version 450
#extension GL_GOOGLE_include_directive : require
// x (N, C, H, W) = sum of the cols entries that read each pixel (gather form, no atomics).
// One invocation per image column, looping over rows.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer Cols { REAL cols[]; };
layout(std430, binding = 1) writeonly buffer X { REAL x[]; };
layout(push_constant) uniform P { uint N, C, H, W, kh, kw, stride, pad, Ho, Wo, c_off, x_off; } p;
void main() {
  uint e = flat_index();
  if (e >= p.N * p.C * p.W) return;
  uint xx = e % p.W, c = (e / p.W) % p.C, n = e / (p.W * p.C);
  uint K = p.C * p.kh * p.kw, P_ = p.Ho * p.Wo;
  uint cbase = p.c_off + (n * K + c * p.kh * p.kw) * P_;
  for (uint y = 0u; y < p.H; ++y) {
    float acc = 0.0;
    for (uint i = 0u; i < p.kh; ++i) {
      int ty = int(y + p.pad) - int(i);
      if (ty < 0 || ty % int(p.stride) != 0) continue;
      uint oy = uint(ty) / p.stride;
      if (oy >= p.Ho) continue;
      for (uint j = 0u; j < p.kw; ++j) {
        int tx = int(xx + p.pad) - int(j);
        if (tx < 0 || tx % int(p.stride) != 0) continue;
        uint ox = uint(tx) / p.stride;
        if (ox >= p.Wo) continue;
        acc += LOAD(cols[cbase + (i * p.kw + j) * P_ + oy * p.Wo + ox]);
      }
    }
    x[p.x_off + ((n * p.C + c) * p.H + y) * p.W + xx] = STORE(acc);
  }
}
