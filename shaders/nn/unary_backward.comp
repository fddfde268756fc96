#version 450
#extension GL_GOOGLE_include_directive : require
// gx = gy * act'(x)
#include "nn_common.glsl"
#include "nn_activation.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// The op is a specialization constant: CPU devices (lavapipe) would evaluate every branch of a
// push-constant switch per element.
layout(constant_id = 0) const uint OP = 0;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) readonly buffer GY { REAL gy[]; };
layout(std430, binding = 2) writeonly buffer GX { REAL gx[]; };
layout(push_constant) uniform P { uint n, x_off, gy_off, gx_off; float alpha; } p;
void main() {
  uint i = flat_index();
  if (i >= p.n) return;
  gx[p.gx_off + i] = STORE(LOAD(gy[p.gy_off + i]) * act_derivative(OP, p.alpha, LOAD(x[p.x_off + i])));
}
