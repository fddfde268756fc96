#version 450
#extension GL_GOOGLE_include_directive : require
// One Adam / AdamW step on a parameter tensor (in place on param, m, v). The learning-rate
// schedule and the bias corrections 1 - beta^t are computed on the host.
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
layout(std430, binding = 0) buffer Param { REAL param[]; };
layout(std430, binding = 1) readonly buffer Grad { REAL grad[]; };
layout(std430, binding = 2) buffer M { REAL m1[]; };
layout(std430, binding = 3) buffer V { REAL m2[]; };
layout(push_constant) uniform P {
  uint n, p_off, g_off, m_off, v_off, decoupled;
  float lr, beta1, beta2, eps, weight_decay, bc1, bc2;
} p;
void main() {
  uint i = flat_index();
  if (i >= p.n) return;
  float w = LOAD(param[p.p_off + i]);
  float g = LOAD(grad[p.g_off + i]);
  if (p.decoupled == 0u) g += p.weight_decay * w;
  float m = p.beta1 * LOAD(m1[p.m_off + i]) + (1.0 - p.beta1) * g;
  float v = p.beta2 * LOAD(m2[p.v_off + i]) + (1.0 - p.beta2) * g * g;
  m1[p.m_off + i] = STORE(m);
  m2[p.v_off + i] = STORE(v);
  float update = (m / p.bc1) / (sqrt(v / p.bc2) + p.eps);
  if (p.decoupled != 0u) update += p.weight_decay * w;
  param[p.p_off + i] = STORE(w - p.lr * update);
}
