#version 450
#extension GL_GOOGLE_include_directive : require
// cols (N, C*kh*kw, Ho*Wo) from x (N, C, H, W); zero outside the padded image.
// One invocation per output column ox of one (n, c, i, j) row, looping over oy: neighbouring
// invocations touch neighbouring addresses, and the index divisions happen once.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Cols { REAL cols[]; };
layout(push_constant) uniform P { uint N, C, H, W, kh, kw, stride, pad, Ho, Wo, x_off, c_off; } p;
void main() {
  uint e = flat_index();
  uint K = p.C * p.kh * p.kw;
  if (e >= p.N * K * p.Wo) return;
  uint ox = e % p.Wo, kk = (e / p.Wo) % K, n = e / (p.Wo * K);
  uint c = kk / (p.kh * p.kw), i = (kk / p.kw) % p.kh, j = kk % p.kw;
  int xx = int(ox * p.stride + j) - int(p.pad);
  bool col_in = xx >= 0 && xx < int(p.W);
  uint src = p.x_off + (n * p.C + c) * p.H * p.W + uint(max(xx, 0));
  uint dst = p.c_off + (n * K + kk) * p.Ho * p.Wo + ox;
  int y = int(i) - int(p.pad);
  for (uint oy = 0u; oy < p.Ho; ++oy, y += int(p.stride)) {
    float v = 0.0;
    if (col_in && y >= 0 && y < int(p.H)) v = LOAD(x[src + uint(y) * p.W]);
    cols[dst + oy * p.Wo] = STORE(v);
  }
}
