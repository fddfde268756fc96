#version 450
#extension GL_GOOGLE_include_directive : require
#include "storage_precision.glsl"
// Packs a (possibly transposed, strided, batched) real matrix into the GEMM operand layout:
// rows of cols4 RGBA texels, zero beyond the source's rows and columns. Element (r, c) of the
// source is in[off + batch*in_batch + r*row_stride + c*col_stride].
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;
layout(set = 0, binding = 0) readonly buffer In { REAL src[]; };
layout(set = 0, binding = 1) writeonly buffer Out { REAL4 dst[]; };

layout(push_constant) uniform Params {
  int rows_out, cols4_out;
  int rows_in, cols_in;
  int row_stride, col_stride, offset, in_batch;
  int out_batch4;
} p;

void pack_texel(int idx, int batch) {
  const int r = idx / p.cols4_out;
  const int c0 = 4 * (idx % p.cols4_out);
  vec4 v = vec4(0.0);
  if (r < p.rows_in) {
    const int base = p.offset + batch * p.in_batch + r * p.row_stride;
    for (int i = 0; i < 4; ++i)
      if (c0 + i < p.cols_in) v[i] = LOAD(src[base + (c0 + i) * p.col_stride]);
  }
  dst[batch * p.out_batch4 + idx] = STORE4(v);
}

// Grid-stride: a big operand (more texels than 64 x the device's workgroup-count limit) is
// covered by fewer workgroups, each packing several texels.
void main() {
  const int batch = int(gl_WorkGroupID.y);
  const int stride = int(gl_NumWorkGroups.x) * 64;
  for (int idx = int(gl_GlobalInvocationID.x); idx < p.rows_out * p.cols4_out; idx += stride) pack_texel(idx, batch);
}
