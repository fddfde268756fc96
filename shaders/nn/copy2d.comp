#version 450
#extension GL_GOOGLE_include_directive : require
// dst[r*dst_ld + c] = src[r*src_ld + c]: concatenation, splitting, slicing.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer Src { REAL src[]; };
layout(std430, binding = 1) writeonly buffer Dst { REAL dst[]; };
layout(push_constant) uniform P { uint rows, cols, src_off, src_ld, dst_off, dst_ld; } p;
void main() {
  uint i = flat_index();
  if (i >= p.rows * p.cols) return;
  uint r = i / p.cols, c = i % p.cols;
  dst[p.dst_off + r * p.dst_ld + c] = src[p.src_off + r * p.src_ld + c];
}
