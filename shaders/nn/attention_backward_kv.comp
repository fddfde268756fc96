#version 450
#extension GL_GOOGLE_include_directive : require
// Fused attention backward, keys side: dK and dV of KB keys per invocation, looping over all
// queries (their q, dO read as RGBA32F texels at addresses uniform across the subgroup).
// p = exp(scale q.k - lse), dqk = scale p (dO.v - rowdot) + dlogits, dV += p dO, dK += dqk q.
#include "nn_common.glsl"
layout(local_size_x = 8) in;
layout(constant_id = 0) const uint HEAD_DIM = 64;
const uint D4 = HEAD_DIM / 4u;
const uint KB = 4u;
const uint LANES = 8u;
layout(set = 0, binding = 0) uniform samplerBuffer Q;
layout(set = 0, binding = 1) uniform samplerBuffer K;
layout(set = 0, binding = 2) uniform samplerBuffer V;
layout(set = 0, binding = 3) uniform samplerBuffer GO;
layout(std430, binding = 4) readonly buffer L { REAL lse[]; };
layout(std430, binding = 5) readonly buffer RD { REAL rowdot[]; };
layout(std430, binding = 6) readonly buffer GL { REAL glogits[]; };
layout(std430, binding = 7) writeonly buffer DK { REAL dk_out[]; };
layout(std430, binding = 8) writeonly buffer DV { REAL dv_out[]; };
layout(push_constant) uniform P {
  uint Lq, Lk, H, C, q_off4, k_off4, v_off4, go_off4, l_off, rd_off, glog_off, nl, dk_off, dv_off;
  float scale;
  int logit_slot[8];  // per head: position in glogits or -1
} p;
void main() {
  uint h = gl_WorkGroupID.y, b = gl_WorkGroupID.z;
  uint first = gl_WorkGroupID.x * (LANES * KB) + gl_LocalInvocationID.x;
  uint C4 = p.C / 4u;
  vec4 kv[KB][D4], vv[KB][D4], dk[KB][D4], dv[KB][D4];
  for (uint r = 0u; r < KB; ++r) {
    uint j = min(first + LANES * r, p.Lk - 1u);
    int kb = int(p.k_off4 + (b * p.Lk + j) * C4 + h * D4);
    int vb = int(p.v_off4 + (b * p.Lk + j) * C4 + h * D4);
    for (uint d = 0u; d < D4; ++d) {
      kv[r][d] = texelFetch(K, kb + int(d));
      vv[r][d] = texelFetch(V, vb + int(d));
      dk[r][d] = vec4(0.0);
      dv[r][d] = vec4(0.0);
    }
  }
  int slot = h < 8u ? p.logit_slot[h] : -1;
  uint glog_base = p.glog_off + (b * p.nl + uint(max(slot, 0))) * p.Lq * p.Lk;
  uint lrow = (b * p.H + h) * p.Lq;
  int qbase = int(p.q_off4 + b * p.Lq * C4 + h * D4);
  int gbase = int(p.go_off4 + b * p.Lq * C4 + h * D4);
  for (uint i = 0u; i < p.Lq; ++i) {
    int qb = qbase + int(i * C4), gb = gbase + int(i * C4);
    vec4 s4[KB], dp4[KB];
    for (uint r = 0u; r < KB; ++r) { s4[r] = vec4(0.0); dp4[r] = vec4(0.0); }
    for (uint d = 0u; d < D4; ++d) {
      vec4 qt = texelFetch(Q, qb + int(d));
      vec4 gt = texelFetch(GO, gb + int(d));
      for (uint r = 0u; r < KB; ++r) { s4[r] += qt * kv[r][d]; dp4[r] += gt * vv[r][d]; }
    }
    float li = LOAD(lse[p.l_off + lrow + i]), di = LOAD(rowdot[p.rd_off + lrow + i]);
    float pr[KB], dqk[KB];
    for (uint r = 0u; r < KB; ++r) {
      pr[r] = exp(p.scale * (s4[r].x + s4[r].y + s4[r].z + s4[r].w) - li);
      dqk[r] = p.scale * pr[r] * (dp4[r].x + dp4[r].y + dp4[r].z + dp4[r].w - di);
      if (slot >= 0) dqk[r] += LOAD(glogits[glog_base + i * p.Lk + min(first + LANES * r, p.Lk - 1u)]);
    }
    for (uint d = 0u; d < D4; ++d) {
      vec4 qt = texelFetch(Q, qb + int(d));
      vec4 gt = texelFetch(GO, gb + int(d));
      for (uint r = 0u; r < KB; ++r) { dv[r][d] += pr[r] * gt; dk[r][d] += dqk[r] * qt; }
    }
  }
  for (uint r = 0u; r < KB; ++r) {
    uint j = first + LANES * r;
    if (j >= p.Lk) continue;
    uint ob = (b * p.Lk + j) * p.C + h * HEAD_DIM;
    for (uint d = 0u; d < D4; ++d)
      for (uint c = 0u; c < 4u; ++c) {
        dk_out[p.dk_off + ob + 4u * d + c] = STORE(dk[r][d][c]);
        dv_out[p.dv_off + ob + 4u * d + c] = STORE(dv[r][d][c]);
      }
  }
}
