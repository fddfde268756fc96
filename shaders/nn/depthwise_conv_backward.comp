#version 450
#extension GL_GOOGLE_include_directive : require
// Depthwise convolution backward. mode 0: gx, one input pixel per invocation (gather form);
// mode 1: gw, one weight tap per invocation, summed over batch and output pixels.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint MODE = 0;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) readonly buffer Wt { REAL w[]; };
layout(std430, binding = 2) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 3) writeonly buffer GX { REAL gx[]; };
layout(std430, binding = 4) writeonly buffer GW { REAL gw[]; };
layout(push_constant) uniform P { uint N, C, H, W, kh, kw, stride, pad, Ho, Wo, x_off, w_off, gy_off, gx_off, gw_off; } p;
void main() {
  uint e = flat_index();
  if (MODE == 0u) {
    if (e >= p.N * p.C * p.H * p.W) return;
    uint xx = e % p.W, y = (e / p.W) % p.H, nc = e / (p.W * p.H), c = nc % p.C;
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
        acc += LOAD(w[p.w_off + (c * p.kh + i) * p.kw + j]) * LOAD(gy[p.gy_off + (nc * p.Ho + oy) * p.Wo + ox]);
      }
    }
    gx[p.gx_off + e] = STORE(acc);
  } else {
    if (e >= p.C * p.kh * p.kw) return;
    uint c = e / (p.kh * p.kw), i = (e / p.kw) % p.kh, j = e % p.kw;
    float acc = 0.0;
    for (uint n = 0u; n < p.N; ++n) {
      uint nc = n * p.C + c;
      for (uint oy = 0u; oy < p.Ho; ++oy) {
        int yy = int(oy * p.stride + i) - int(p.pad);
        if (yy < 0 || yy >= int(p.H)) continue;
        for (uint ox = 0u; ox < p.Wo; ++ox) {
          int xx = int(ox * p.stride + j) - int(p.pad);
          if (xx < 0 || xx >= int(p.W)) continue;
          acc += LOAD(gy[p.gy_off + (nc * p.Ho + oy) * p.Wo + ox]) * LOAD(x[p.x_off + (nc * p.H + uint(yy)) * p.W + uint(xx)]);
        }
      }
    }
    gw[p.gw_off + e] = STORE(acc);
  }
}
