#version 450
#extension GL_GOOGLE_include_directive : require
// cols (N, C*kh*kw, Ho*Wo) from x (N, C, H, W); zero outside the padded image.
#include "nn_common.glsl"
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Cols { REAL cols[]; };
layout(push_constant) uniform P { uint N, C, H, W, kh, kw, stride, pad, Ho, Wo, x_off, c_off; } p;
void main() {
  uint e = flat_index();
  uint P_ = p.Ho * p.Wo, K = p.C * p.kh * p.kw;
  if (e >= p.N * K * P_) return;
  uint pix = e % P_, kk = (e / P_) % K, n = e / (P_ * K);
  uint c = kk / (p.kh * p.kw), i = (kk / p.kw) % p.kh, j = kk % p.kw;
  int y = int((pix / p.Wo) * p.stride + i) - int(p.pad);
  int xx = int((pix % p.Wo) * p.stride + j) - int(p.pad);
  float v = 0.0;
  if (y >= 0 && y < int(p.H) && xx >= 0 && xx < int(p.W))
    v = LOAD(x[p.x_off + ((n * p.C + c) * p.H + uint(y)) * p.W + uint(xx)]);
  cols[p.c_off + e] = STORE(v);
}
