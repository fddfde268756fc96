#version 450
#extension GL_GOOGLE_include_directive : require
// unary.comp four elements at a time (vec4 loads and stores), for tensors whose size and
// offsets are multiples of 4 (see binary_vec4.comp for why).
#include "nn_common.glsl"
#include "nn_activation.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(constant_id = 0) const uint OP = 0;
layout(std430, binding = 0) readonly buffer X { REAL4 x[]; };
layout(std430, binding = 1) writeonly buffer Y { REAL4 y[]; };
layout(push_constant) uniform P { uint n4, x_off4, y_off4; float alpha; } p;
void main() {
  uint i = flat_index();
  if (i >= p.n4) return;
  vec4 v = LOAD4(x[p.x_off4 + i]);
  y[p.y_off4 + i] = STORE4(vec4(act_forward(OP, p.alpha, v.x), act_forward(OP, p.alpha, v.y),
                                act_forward(OP, p.alpha, v.z), act_forward(OP, p.alpha, v.w)));
}
