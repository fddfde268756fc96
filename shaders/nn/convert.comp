#version 450
#extension GL_GOOGLE_include_directive : require
// y[i] = x[i] in the other storage type. The fp16-storage build (REAL = float16_t) is the one
// dispatched: WIDEN = 1 reads fp16 and writes fp32, WIDEN = 0 the reverse. Each binding is
// declared in both types (aliases of one descriptor); only one of each pair is used.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(constant_id = 0) const uint WIDEN = 1;
layout(std430, binding = 0) readonly buffer XStorage { REAL x_storage[]; };
layout(std430, binding = 0) readonly buffer XFloat { float x_float[]; };
layout(std430, binding = 1) writeonly buffer YStorage { REAL y_storage[]; };
layout(std430, binding = 1) writeonly buffer YFloat { float y_float[]; };
layout(push_constant) uniform P { uint n, x_off, y_off; } p;
void main() {
  uint i = flat_index();
  if (i >= p.n) return;
  if (WIDEN == 1)
    y_float[p.y_off + i] = LOAD(x_storage[p.x_off + i]);
  else
    y_storage[p.y_off + i] = STORE(x_float[p.x_off + i]);
}
