#version 450
#extension GL_GOOGLE_include_directive : require
// Fused scaled dot-product attention, one query row of one head per invocation, online
// softmax over blocks of keys. q, k, v, o: (B, L, H*D) with heads interleaved in the channels;
// lse (B, H, Lq) = log-sum-exp of the scaled logits, kept for the backward.
// Invocations of a subgroup share (b, h) and walk the same keys, so K/V loads are uniform.
#include "nn_common.glsl"
layout(local_size_x = 16) in;
layout(constant_id = 0) const uint HEAD_DIM = 64;
const uint BLOCK = 16;
layout(std430, binding = 0) readonly buffer Q { REAL q[]; };
layout(std430, binding = 1) readonly buffer K { REAL k[]; };
layout(std430, binding = 2) readonly buffer V { REAL v[]; };
layout(std430, binding = 3) writeonly buffer O { REAL o[]; };
layout(std430, binding = 4) writeonly buffer L { REAL lse[]; };
layout(push_constant) uniform P { uint Lq, Lk, H, C, q_off, k_off, v_off, o_off, l_off; float scale; } p;
void main() {
  // h and b come from the workgroup id so that the compiler sees K/V addresses as uniform
  // (scalar loads + broadcast instead of gathers); out-of-range lanes compute a clamped row.
  uint h = gl_WorkGroupID.y, b = gl_WorkGroupID.z;
  uint q_row = gl_GlobalInvocationID.x;
  uint qi = min(q_row, p.Lq - 1u);
  float qv[HEAD_DIM];
  float acc[HEAD_DIM];
  uint qb = p.q_off + (b * p.Lq + qi) * p.C + h * HEAD_DIM;
  for (uint d = 0u; d < HEAD_DIM; ++d) { qv[d] = LOAD(q[qb + d]) * p.scale; acc[d] = 0.0; }
  float m = -1e30, l = 0.0;
  float s[BLOCK];
  for (uint j0 = 0u; j0 < p.Lk; j0 += BLOCK) {
    uint nb = min(BLOCK, p.Lk - j0);
    float bm = m;
    for (uint t = 0u; t < nb; ++t) {
      uint kb = p.k_off + (b * p.Lk + j0 + t) * p.C + h * HEAD_DIM;
      float dot = 0.0;
      for (uint d = 0u; d < HEAD_DIM; ++d) dot += qv[d] * LOAD(k[kb + d]);
      s[t] = dot;
      bm = max(bm, dot);
    }
    float corr = exp(m - bm);
    l *= corr;
    for (uint d = 0u; d < HEAD_DIM; ++d) acc[d] *= corr;
    for (uint t = 0u; t < nb; ++t) {
      float e = exp(s[t] - bm);
      l += e;
      uint vb = p.v_off + (b * p.Lk + j0 + t) * p.C + h * HEAD_DIM;
      for (uint d = 0u; d < HEAD_DIM; ++d) acc[d] += e * LOAD(v[vb + d]);
    }
    m = bm;
  }
  if (q_row >= p.Lq) return;
  float inv = 1.0 / l;
  uint ob = p.o_off + (b * p.Lq + qi) * p.C + h * HEAD_DIM;
  for (uint d = 0u; d < HEAD_DIM; ++d) o[ob + d] = STORE(acc[d] * inv);
  lse[p.l_off + (b * p.H + h) * p.Lq + qi] = STORE(m + log(l));
}
