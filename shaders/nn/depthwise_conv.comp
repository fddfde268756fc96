#version 450
#extension GL_GOOGLE_include_directive : require
// Depthwise convolution with a KH x KW kernel and stride S (specialization constants, so the
// taps and the input window sit in registers and the loops unroll). One invocation computes OC
// neighbouring output columns of one plane (OC = 2 on CPU devices, 1 on GPUs), walking down the
// output rows with a rolling window of KH input rows: each step loads only the S new rows, so an
// output costs ((OC - 1) * S + KW) * S / OC loads instead of KH * KW (2 instead of 9 for 3x3,
// stride 1, OC = 2). has_bias = 0: no bias. ACT: the activation applied before the store.
#include "nn_common.glsl"
#include "nn_activation.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint KH = 3;
layout(constant_id = 1) const uint KW = 3;
layout(constant_id = 2) const uint S = 1;
layout(constant_id = 3) const uint OC = 4;
layout(constant_id = 4) const uint ACT = 0;  // Activation: 0 none, 1 ReLU, 3 hard swish
layout(constant_id = 5) const float ACT_SCALE = 1.0;  // multiplies the activation's output
const uint IW = (OC - 1u) * S + KW;  // input columns one invocation reads
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) readonly buffer Wt { REAL w[]; };
layout(std430, binding = 2) readonly buffer Bs { REAL bias[]; };
layout(std430, binding = 3) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint N, C, H, W, kh, kw, stride, pad, Ho, Wo, x_off, w_off, b_off, y_off, has_bias; } p;

float win[KH][IW];
bool col_ok[IW];
uint col[IW];

// Window row r <- input row yy of the plane starting at xb (zeros outside the image).
void load_row(uint r, int yy, uint xb) {
  bool row_ok = yy >= 0 && yy < int(p.H);
  uint row = xb + uint(clamp(yy, 0, int(p.H) - 1)) * p.W;
  for (uint j = 0u; j < IW; ++j) win[r][j] = (row_ok && col_ok[j]) ? float(LOAD(x[row + col[j]])) : 0.0;
}

void main() {
  uint e = flat_index();
  uint col_groups = (p.Wo + OC - 1u) / OC;
  if (e >= p.N * p.C * col_groups) return;
  uint ox0 = (e % col_groups) * OC, nc = e / col_groups, c = nc % p.C;
  float b0 = p.has_bias != 0u ? LOAD(bias[p.b_off + c]) : 0.0;
  float wt[KH * KW];
  for (uint t = 0u; t < KH * KW; ++t) wt[t] = LOAD(w[p.w_off + c * KH * KW + t]);
  int x0 = int(ox0 * S) - int(p.pad);
  for (uint j = 0u; j < IW; ++j) {
    int xx = x0 + int(j);
    col_ok[j] = xx >= 0 && xx < int(p.W);
    col[j] = uint(clamp(xx, 0, int(p.W) - 1));
  }
  uint xb = p.x_off + nc * p.H * p.W;
  uint yb = p.y_off + nc * p.Ho * p.Wo + ox0;
  for (uint i = 0u; i < KH; ++i) load_row(i, int(i) - int(p.pad), xb);
  for (uint oy = 0u; oy < p.Ho; ++oy) {
    if (oy > 0u) {
      int top = int(oy * S) - int(p.pad);
      if (S < KH) {
        for (uint i = 0u; i + S < KH; ++i)
          for (uint j = 0u; j < IW; ++j) win[i][j] = win[i + S][j];
        for (uint i = KH - S; i < KH; ++i) load_row(i, top + int(i), xb);
      } else {
        for (uint i = 0u; i < KH; ++i) load_row(i, top + int(i), xb);
      }
    }
    for (uint k = 0u; k < OC; ++k) {
      float acc = b0;
      for (uint i = 0u; i < KH; ++i)
        for (uint j = 0u; j < KW; ++j) acc += wt[i * KW + j] * win[i][k * S + j];
      if (ACT == 1u) acc = ACT_SCALE * max(acc, 0.0);
      if (ACT == 3u) acc = ACT_SCALE * hard_swish(acc);
      if (ox0 + k < p.Wo) y[yb + oy * p.Wo + k] = STORE(acc);
    }
  }
}
