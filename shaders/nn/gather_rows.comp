#version 450
#extension GL_GOOGLE_include_directive : require
// y[m, c] = x[index[m], c]
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) readonly buffer I { int index[]; };
layout(std430, binding = 2) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint M, C, x_off, i_off, y_off; } p;
void main() {
  uint e = flat_index();
  if (e >= p.M * p.C) return;
  uint m = e / p.C, c = e % p.C;
  y[p.y_off + e] = x[p.x_off + uint(index[p.i_off + m]) * p.C + c];
}
