#version 450
#extension GL_GOOGLE_include_directive : require
// Softmax: gx = y * (gy - <gy, y>); log-softmax: gx = gy - exp(y) * sum(gy).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer Y { REAL y[]; };
layout(std430, binding = 1) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 2) writeonly buffer GX { REAL gx[]; };
layout(push_constant) uniform P { uint rows, cols, y_off, gy_off, gx_off, log_out; } p;
void main() {
  uint r = flat_index();
  if (r >= p.rows) return;
  uint yb = p.y_off + r * p.cols, gb = p.gy_off + r * p.cols, xb = p.gx_off + r * p.cols;
  float dot = 0.0;
  if (p.log_out != 0u) {
    for (uint c = 0u; c < p.cols; ++c) dot += LOAD(gy[gb + c]);
    for (uint c = 0u; c < p.cols; ++c) gx[xb + c] = STORE(LOAD(gy[gb + c]) - exp(LOAD(y[yb + c])) * dot);
  } else {
    for (uint c = 0u; c < p.cols; ++c) dot += LOAD(gy[gb + c]) * LOAD(y[yb + c]);
    for (uint c = 0u; c < p.cols; ++c) gx[xb + c] = STORE(LOAD(y[yb + c]) * (LOAD(gy[gb + c]) - dot));
  }
}
