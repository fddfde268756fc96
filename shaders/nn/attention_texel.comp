#version 450
#extension GL_GOOGLE_include_directive : require
// Fused attention with K and V read as RGBA32F uniform texel buffers (much faster than storage
// buffers on CPU implementations such as lavapipe). Same contract as attention.comp; needs
// the head dimension, the channel count and the K/V offsets in multiples of 4 floats.
#include "nn_common.glsl"
layout(local_size_x = 16) in;
layout(constant_id = 0) const uint HEAD_DIM = 64;
const uint D4 = HEAD_DIM / 4u;
const uint BLOCK = 16;
layout(std430, binding = 0) readonly buffer Q { REAL q[]; };
layout(set = 0, binding = 1) uniform samplerBuffer K;
layout(set = 0, binding = 2) uniform samplerBuffer V;
layout(std430, binding = 3) writeonly buffer O { REAL o[]; };
layout(std430, binding = 4) writeonly buffer L { REAL lse[]; };
layout(push_constant) uniform P { uint Lq, Lk, H, C, q_off, k_off4, v_off4, o_off, l_off; float scale; } p;
void main() {
  // h and b from the workgroup id: the K/V addresses are uniform across the subgroup.
  uint h = gl_WorkGroupID.y, b = gl_WorkGroupID.z;
  uint q_row = gl_GlobalInvocationID.x;
  uint qi = min(q_row, p.Lq - 1u);
  uint C4 = p.C / 4u;
  vec4 qv[D4];
  vec4 acc[D4];
  uint qb = p.q_off + (b * p.Lq + qi) * p.C + h * HEAD_DIM;
  for (uint d = 0u; d < D4; ++d) {
    qv[d] = vec4(LOAD(q[qb + 4u * d]), LOAD(q[qb + 4u * d + 1u]), LOAD(q[qb + 4u * d + 2u]), LOAD(q[qb + 4u * d + 3u])) * p.scale;
    acc[d] = vec4(0.0);
  }
  float m = -1e30, l = 0.0;
  float s[BLOCK];
  int kbase = int(p.k_off4 + b * p.Lk * C4 + h * D4);
  int vbase = int(p.v_off4 + b * p.Lk * C4 + h * D4);
  for (uint j0 = 0u; j0 < p.Lk; j0 += BLOCK) {
    uint nb = min(BLOCK, p.Lk - j0);
    float bm = m;
    for (uint t = 0u; t < nb; ++t) {
      int kb = kbase + int((j0 + t) * C4);
      vec4 d4 = vec4(0.0);
      for (uint d = 0u; d < D4; ++d) d4 += qv[d] * texelFetch(K, kb + int(d));
      float dot_qk = d4.x + d4.y + d4.z + d4.w;
      s[t] = dot_qk;
      bm = max(bm, dot_qk);
    }
    float corr = exp(m - bm);
    l *= corr;
    for (uint d = 0u; d < D4; ++d) acc[d] *= corr;
    for (uint t = 0u; t < nb; ++t) {
      float e = exp(s[t] - bm);
      l += e;
      int vb = vbase + int((j0 + t) * C4);
      for (uint d = 0u; d < D4; ++d) acc[d] += e * texelFetch(V, vb + int(d));
    }
    m = bm;
  }
  if (q_row >= p.Lq) return;
  float inv = 1.0 / l;
  uint ob = p.o_off + (b * p.Lq + qi) * p.C + h * HEAD_DIM;
  for (uint d = 0u; d < D4; ++d) {
    vec4 r = acc[d] * inv;
    o[ob + 4u * d] = STORE(r.x);
    o[ob + 4u * d + 1u] = STORE(r.y);
    o[ob + 4u * d + 2u] = STORE(r.z);
    o[ob + 4u * d + 3u] = STORE(r.w);
  }
  lse[p.l_off + (b * p.H + h) * p.Lq + qi] = STORE(m + log(l));
}
