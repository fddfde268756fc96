#version 450
#extension GL_GOOGLE_include_directive : require
// y (contiguous, shape[0..rank)) [i_0, ..., i_rank-1] = x[sum_j i_j * stride[j]]: axes permuted
// (the strides are x's, in y's axis order).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint n, rank, x_off, y_off; uint shape[8]; uint stride[8]; } p;
void main() {
  uint e = flat_index();
  if (e >= p.n) return;
  uint rest = e, src = 0u;
  for (int j = int(p.rank) - 1; j >= 0; --j) {
    src += (rest % p.shape[j]) * p.stride[j];
    rest /= p.shape[j];
  }
  y[p.y_off + e] = x[p.x_off + src];
}
