#version 450
#extension GL_GOOGLE_include_directive : require
// Softmax (log = 0) or log-softmax (log = 1) of each row; one invocation per row.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint rows, cols, x_off, y_off, log_out; } p;
void main() {
  uint r = flat_index();
  if (r >= p.rows) return;
  uint xb = p.x_off + r * p.cols, yb = p.y_off + r * p.cols;
  float mx = LOAD(x[xb]);
  for (uint c = 1u; c < p.cols; ++c) mx = max(mx, LOAD(x[xb + c]));
  float s = 0.0;
  for (uint c = 0u; c < p.cols; ++c) s += exp(LOAD(x[xb + c]) - mx);
  if (p.log_out != 0u) {
    float lse = mx + log(s);
    for (uint c = 0u; c < p.cols; ++c) y[yb + c] = STORE(LOAD(x[xb + c]) - lse);
  } else {
    float inv = 1.0 / s;
    for (uint c = 0u; c < p.cols; ++c) y[yb + c] = STORE(exp(LOAD(x[xb + c]) - mx) * inv);
  }
}
