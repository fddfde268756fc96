#version 450
#extension GL_GOOGLE_include_directive : require
// Fused attention with K and V read as RGBA32F uniform texel buffers (much faster than storage
// buffers on CPU implementations such as lavapipe). Same contract as attention.comp; needs the
// head dimension and the K/V offsets in multiples of 4 floats.
// Each invocation owns QB queries (strided by the workgroup size) so that every K/V texel it
// fetches feeds 4*QB multiply-adds; invocations of a workgroup share (b, h), so the fetch
// addresses are uniform across the subgroup.
#include "nn_common.glsl"
layout(local_size_x = 8) in;
layout(constant_id = 0) const uint HEAD_DIM = 64;
const uint D4 = HEAD_DIM / 4u;
const uint QB = 6u;     // queries per invocation
const uint LANES = 8u;  // invocations per workgroup (one lavapipe subgroup)
const uint KB = 4u;     // keys per block of the online softmax
layout(std430, binding = 0) readonly buffer Q { REAL q[]; };
layout(set = 0, binding = 1) uniform samplerBuffer K;
layout(set = 0, binding = 2) uniform samplerBuffer V;
layout(std430, binding = 3) writeonly buffer O { REAL o[]; };
layout(std430, binding = 4) writeonly buffer L { REAL lse[]; };
layout(push_constant) uniform P { uint Lq, Lk, H, C, q_off, k_off4, v_off4, o_off, l_off; float scale; } p;
void main() {
  uint h = gl_WorkGroupID.y, b = gl_WorkGroupID.z;
  uint first = gl_WorkGroupID.x * (LANES * QB) + gl_LocalInvocationID.x;
  uint C4 = p.C / 4u;
  vec4 qv[QB][D4];
  vec4 acc[QB][D4];
  float m[QB], l[QB];
  for (uint r = 0u; r < QB; ++r) {
    uint qi = min(first + LANES * r, p.Lq - 1u);  // out-of-range rows compute a copy, never stored
    uint qb = p.q_off + (b * p.Lq + qi) * p.C + h * HEAD_DIM;
    for (uint d = 0u; d < D4; ++d) {
      qv[r][d] = vec4(LOAD(q[qb + 4u * d]), LOAD(q[qb + 4u * d + 1u]), LOAD(q[qb + 4u * d + 2u]),
                      LOAD(q[qb + 4u * d + 3u])) * p.scale;
      acc[r][d] = vec4(0.0);
    }
    m[r] = -1e30;
    l[r] = 0.0;
  }
  int kbase = int(p.k_off4 + b * p.Lk * C4 + h * D4);
  int vbase = int(p.v_off4 + b * p.Lk * C4 + h * D4);
  // KB keys at a time with constant-bound inner loops: after unrolling every array index is a
  // constant, so nothing is addressed indirectly (indirect per-lane arrays are slow on CPUs), and
  // the running maximum, its correction exp and the rescaling of acc happen once per block.
  uint j = 0u;
  for (; j + KB <= p.Lk; j += KB) {
    float sc[QB][KB];
    for (uint t = 0u; t < KB; ++t) {
      int kb = kbase + int((j + t) * C4);
      vec4 s4[QB];
      for (uint r = 0u; r < QB; ++r) s4[r] = vec4(0.0);
      for (uint d = 0u; d < D4; ++d) {
        vec4 kt = texelFetch(K, kb + int(d));
        for (uint r = 0u; r < QB; ++r) s4[r] += qv[r][d] * kt;
      }
      for (uint r = 0u; r < QB; ++r) sc[r][t] = s4[r].x + s4[r].y + s4[r].z + s4[r].w;
    }
    float e[QB][KB], corr[QB];
    for (uint r = 0u; r < QB; ++r) {
      float mn = m[r];
      for (uint t = 0u; t < KB; ++t) mn = max(mn, sc[r][t]);
      corr[r] = exp(m[r] - mn);
      float sum = 0.0;
      for (uint t = 0u; t < KB; ++t) {
        e[r][t] = exp(sc[r][t] - mn);
        sum += e[r][t];
      }
      l[r] = l[r] * corr[r] + sum;
      m[r] = mn;
    }
    for (uint r = 0u; r < QB; ++r)
      for (uint d = 0u; d < D4; ++d) acc[r][d] *= corr[r];
    for (uint t = 0u; t < KB; ++t) {
      int vb = vbase + int((j + t) * C4);
      for (uint d = 0u; d < D4; ++d) {
        vec4 vt = texelFetch(V, vb + int(d));
        for (uint r = 0u; r < QB; ++r) acc[r][d] += e[r][t] * vt;
      }
    }
  }
  for (; j < p.Lk; ++j) {  // the last Lk % KB keys, one at a time
    int kb = kbase + int(j * C4);
    vec4 s4[QB];
    for (uint r = 0u; r < QB; ++r) s4[r] = vec4(0.0);
    for (uint d = 0u; d < D4; ++d) {
      vec4 kt = texelFetch(K, kb + int(d));
      for (uint r = 0u; r < QB; ++r) s4[r] += qv[r][d] * kt;
    }
    float e[QB], corr[QB];
    for (uint r = 0u; r < QB; ++r) {
      float sc = s4[r].x + s4[r].y + s4[r].z + s4[r].w;
      float mn = max(m[r], sc);
      corr[r] = exp(m[r] - mn);
      e[r] = exp(sc - mn);
      l[r] = l[r] * corr[r] + e[r];
      m[r] = mn;
    }
    int vb = vbase + int(j * C4);
    for (uint d = 0u; d < D4; ++d) {
      vec4 vt = texelFetch(V, vb + int(d));
      for (uint r = 0u; r < QB; ++r) acc[r][d] = acc[r][d] * corr[r] + e[r] * vt;
    }
  }
  for (uint r = 0u; r < QB; ++r) {
    uint qi = first + LANES * r;
    if (qi >= p.Lq) continue;
    float inv = 1.0 / l[r];
    uint ob = p.o_off + (b * p.Lq + qi) * p.C + h * HEAD_DIM;
    for (uint d = 0u; d < D4; ++d) {
      vec4 res = acc[r][d] * inv;
      o[ob + 4u * d] = STORE(res.x);
      o[ob + 4u * d + 1u] = STORE(res.y);
      o[ob + 4u * d + 2u] = STORE(res.z);
      o[ob + 4u * d + 3u] = STORE(res.w);
    }
    lse[p.l_off + (b * p.H + h) * p.Lq + qi] = STORE(m[r] + log(l[r]));
  }
}
