#version 450
#extension GL_GOOGLE_include_directive : require
// gather_rows.comp four channels at a time (vec4 loads and stores), for rows whose length and
// offsets are multiples of 4 (see binary_vec4.comp for why).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL4 x[]; };
layout(std430, binding = 1) readonly buffer I { int index[]; };
layout(std430, binding = 2) writeonly buffer Y { REAL4 y[]; };
layout(push_constant) uniform P { uint M, C4, x_off4, i_off, y_off4; } p;
void main() {
  uint e = flat_index();
  if (e >= p.M * p.C4) return;
  uint m = e / p.C4, c = e % p.C4;
  y[p.y_off4 + e] = x[p.x_off4 + uint(index[p.i_off + m]) * p.C4 + c];
}
