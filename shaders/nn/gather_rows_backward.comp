#version 450
#extension GL_GOOGLE_include_directive : require
// gx[r, c] = sum of gy[pos, c] over the output rows pos that gathered row r (CSR lists).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 1) readonly buffer Off { int offsets[]; };
layout(std430, binding = 2) readonly buffer Pos { int positions[]; };
layout(std430, binding = 3) writeonly buffer GX { REAL gx[]; };
layout(push_constant) uniform P { uint R, C, gy_off, o_off, p_off, gx_off; } p;
void main() {
  uint e = flat_index();
  if (e >= p.R * p.C) return;
  uint r = e / p.C, c = e % p.C;
  float acc = 0.0;
  for (int k = offsets[p.o_off + r]; k < offsets[p.o_off + r + 1u]; ++k)
    acc += LOAD(gy[p.gy_off + uint(positions[p.p_off + uint(k)]) * p.C + c]);
  gx[p.gx_off + e] = STORE(acc);
}
