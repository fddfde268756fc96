#version 450
#extension GL_GOOGLE_include_directive : require
// Fused attention backward, queries side: dQ of QB queries per invocation, looping over all
// keys (k, v read as RGBA32F texels at addresses uniform across the subgroup).
// dqk = scale p (dO.v - rowdot) + dlogits, dQ += dqk k.
#include "nn_common.glsl"
layout(local_size_x = 8) in;
layout(constant_id = 0) const uint HEAD_DIM = 64;
const uint D4 = HEAD_DIM / 4u;
const uint QB = 4u;
const uint LANES = 8u;
layout(set = 0, binding = 0) uniform samplerBuffer Q;
layout(set = 0, binding = 1) uniform samplerBuffer K;
layout(set = 0, binding = 2) uniform samplerBuffer V;
layout(set = 0, binding = 3) uniform samplerBuffer GO;
layout(std430, binding = 4) readonly buffer L { REAL lse[]; };
layout(std430, binding = 5) readonly buffer RD { REAL rowdot[]; };
layout(std430, binding = 6) readonly buffer GL { REAL glogits[]; };
layout(std430, binding = 7) writeonly buffer DQ { REAL dq_out[]; };
layout(push_constant) uniform P {
  uint Lq, Lk, H, C, q_off4, k_off4, v_off4, go_off4, l_off, rd_off, glog_off, nl, dq_off, unused;
  float scale;
  int logit_slot[8];
} p;
void main() {
  uint h = gl_WorkGroupID.y, b = gl_WorkGroupID.z;
  uint first = gl_WorkGroupID.x * (LANES * QB) + gl_LocalInvocationID.x;
  uint C4 = p.C / 4u;
  vec4 qv[QB][D4], gv[QB][D4], dq[QB][D4];
  float li[QB], di[QB];
  uint lrow = (b * p.H + h) * p.Lq;
  for (uint r = 0u; r < QB; ++r) {
    uint i = min(first + LANES * r, p.Lq - 1u);
    int qb = int(p.q_off4 + (b * p.Lq + i) * C4 + h * D4);
    int gb = int(p.go_off4 + (b * p.Lq + i) * C4 + h * D4);
    for (uint d = 0u; d < D4; ++d) {
      qv[r][d] = texelFetch(Q, qb + int(d));
      gv[r][d] = texelFetch(GO, gb + int(d));
      dq[r][d] = vec4(0.0);
    }
    li[r] = LOAD(lse[p.l_off + lrow + i]);
    di[r] = LOAD(rowdot[p.rd_off + lrow + i]);
  }
  int slot = h < 8u ? p.logit_slot[h] : -1;
  uint glog_base = p.glog_off + (b * p.nl + uint(max(slot, 0))) * p.Lq * p.Lk;
  int kbase = int(p.k_off4 + b * p.Lk * C4 + h * D4);
  int vbase = int(p.v_off4 + b * p.Lk * C4 + h * D4);
  for (uint j = 0u; j < p.Lk; ++j) {
    int kb = kbase + int(j * C4), vb = vbase + int(j * C4);
    vec4 s4[QB], dp4[QB];
    for (uint r = 0u; r < QB; ++r) { s4[r] = vec4(0.0); dp4[r] = vec4(0.0); }
    for (uint d = 0u; d < D4; ++d) {
      vec4 kt = texelFetch(K, kb + int(d));
      vec4 vt = texelFetch(V, vb + int(d));
      for (uint r = 0u; r < QB; ++r) { s4[r] += qv[r][d] * kt; dp4[r] += gv[r][d] * vt; }
    }
    float dqk[QB];
    for (uint r = 0u; r < QB; ++r) {
      float pr = exp(p.scale * (s4[r].x + s4[r].y + s4[r].z + s4[r].w) - li[r]);
      dqk[r] = p.scale * pr * (dp4[r].x + dp4[r].y + dp4[r].z + dp4[r].w - di[r]);
      if (slot >= 0) dqk[r] += LOAD(glogits[glog_base + min(first + LANES * r, p.Lq - 1u) * p.Lk + j]);
    }
    for (uint d = 0u; d < D4; ++d) {
      vec4 kt = texelFetch(K, kb + int(d));
      for (uint r = 0u; r < QB; ++r) dq[r][d] += dqk[r] * kt;
    }
  }
  for (uint r = 0u; r < QB; ++r) {
    uint i = first + LANES * r;
    if (i >= p.Lq) continue;
    uint ob = (b * p.Lq + i) * p.C + h * HEAD_DIM;
    for (uint d = 0u; d < D4; ++d)
      for (uint c = 0u; c < 4u; ++c) dq_out[p.dq_off + ob + 4u * d + c] = STORE(dq[r][d][c]);
  }
}
