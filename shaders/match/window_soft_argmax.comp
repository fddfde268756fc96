#version 450
#extension GL_GOOGLE_include_directive : require
// Window soft-argmax, one map per invocation: argmax of the map, then the expectation of
// (u, v) under a softmax restricted to the (2r+1)^2 window around it (clipped at borders).
// mode 0: forward (y, centre); mode 1: backward (gs from gy, using the saved centre and y).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint MODE = 0;
layout(std430, binding = 0) readonly buffer S { REAL s[]; };
layout(std430, binding = 1) buffer Y { REAL y[]; };
layout(std430, binding = 2) buffer Ctr { int centre[]; };
layout(std430, binding = 3) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 4) writeonly buffer GS { REAL gs[]; };
layout(push_constant) uniform P { uint M, H, W, radius, s_off, y_off, c_off, gy_off, gs_off; float inv_t; } p;
void main() {
  uint m = flat_index();
  if (m >= p.M) return;
  uint base = p.s_off + m * p.H * p.W;
  uint at = 0u;
  if (MODE == 0u) {
    float best = LOAD(s[base]);
    for (uint i = 1u; i < p.H * p.W; ++i) {
      float v = LOAD(s[base + i]);
      if (v > best) { best = v; at = i; }
    }
    centre[p.c_off + m] = int(at);
  } else {
    at = uint(centre[p.c_off + m]);
  }
  int cy = int(at / p.W), cx = int(at % p.W), r = int(p.radius);
  uint y0 = uint(max(0, cy - r)), y1 = uint(min(int(p.H) - 1, cy + r));
  uint x0 = uint(max(0, cx - r)), x1 = uint(min(int(p.W) - 1, cx + r));
  float mx = LOAD(s[base + at]) * p.inv_t;
  float z = 0.0, su = 0.0, sv = 0.0;
  for (uint yy = y0; yy <= y1; ++yy)
    for (uint xx = x0; xx <= x1; ++xx) {
      float e = exp(LOAD(s[base + yy * p.W + xx]) * p.inv_t - mx);
      z += e;
      su += e * float(xx);
      sv += e * float(yy);
    }
  if (MODE == 0u) {
    y[p.y_off + 2u * m] = STORE(su / z);
    y[p.y_off + 2u * m + 1u] = STORE(sv / z);
    return;
  }
  float u = su / z, v = sv / z;
  float gu = LOAD(gy[p.gy_off + 2u * m]), gv = LOAD(gy[p.gy_off + 2u * m + 1u]);
  uint gb = p.gs_off + m * p.H * p.W;
  for (uint i = 0u; i < p.H * p.W; ++i) gs[gb + i] = STORE(0.0);
  for (uint yy = y0; yy <= y1; ++yy)
    for (uint xx = x0; xx <= x1; ++xx) {
      float pr = exp(LOAD(s[base + yy * p.W + xx]) * p.inv_t - mx) / z;
      gs[gb + yy * p.W + xx] = STORE(pr * p.inv_t * ((float(xx) - u) * gu + (float(yy) - v) * gv));
    }
}
