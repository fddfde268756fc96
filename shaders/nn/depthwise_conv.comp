#version 450
#extension GL_GOOGLE_include_directive : require
// Depthwise convolution with a KH x KW kernel (specialization constants, so the taps sit in
// registers and the tap loops unroll). One invocation per output column of one plane, looping
// over output rows: neighbouring invocations read neighbouring pixels. has_bias = 0: no bias.
#include "nn_common.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint KH = 3;
layout(constant_id = 1) const uint KW = 3;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) readonly buffer Wt { REAL w[]; };
layout(std430, binding = 2) readonly buffer Bs { REAL bias[]; };
layout(std430, binding = 3) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint N, C, H, W, kh, kw, stride, pad, Ho, Wo, x_off, w_off, b_off, y_off, has_bias; } p;
void main() {
  uint e = flat_index();
  if (e >= p.N * p.C * p.Wo) return;
  uint ox = e % p.Wo, nc = e / p.Wo, c = nc % p.C;
  float b0 = p.has_bias != 0u ? LOAD(bias[p.b_off + c]) : 0.0;
  float wt[KH * KW];
  bool col_ok[KW];
  uint col[KW];
  for (uint t = 0u; t < KH * KW; ++t) wt[t] = LOAD(w[p.w_off + c * KH * KW + t]);
  for (uint j = 0u; j < KW; ++j) {
    int xx = int(ox * p.stride + j) - int(p.pad);
    col_ok[j] = xx >= 0 && xx < int(p.W);
    col[j] = uint(clamp(xx, 0, int(p.W) - 1));
  }
  uint xb = p.x_off + nc * p.H * p.W;
  uint yb = p.y_off + nc * p.Ho * p.Wo + ox;
  for (uint oy = 0u; oy < p.Ho; ++oy) {
    float acc = b0;
    for (uint i = 0u; i < KH; ++i) {
      int yy = int(oy * p.stride + i) - int(p.pad);
      if (yy < 0 || yy >= int(p.H)) continue;
      uint row = xb + uint(yy) * p.W;
      for (uint j = 0u; j < KW; ++j)
        if (col_ok[j]) acc += wt[i * KW + j] * LOAD(x[row + col[j]]);
    }
    y[yb + oy * p.Wo] = STORE(acc);
  }
}
