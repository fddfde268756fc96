#version 450
#extension GL_GOOGLE_include_directive : require
// y = act(x) for the activations of nn_activation.glsl.
#include "nn_common.glsl"
#include "nn_activation.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// The op is a specialization constant: CPU devices (lavapipe) would evaluate every branch of a
// push-constant switch per element.
layout(constant_id = 0) const uint OP = 0;
layout(std430, binding = 0) readonly buffer X { REAL x[]; };
layout(std430, binding = 1) writeonly buffer Y { REAL y[]; };
layout(push_constant) uniform P { uint n, x_off, y_off; float alpha; } p;
void main() {
  uint i = flat_index();
  if (i >= p.n) return;
  y[p.y_off + i] = STORE(act_forward(OP, p.alpha, LOAD(x[p.x_off + i])));
}
