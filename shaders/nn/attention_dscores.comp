#version 450
#extension GL_GOOGLE_include_directive : require
// Attention backward, step 2, one (head, query) row per invocation:
// dp = scale * p * (dp - <dO, O>)  (o, go: (Lq, H*D)).
#include "nn_common.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Pr { REAL prob[]; };
layout(std430, binding = 1) buffer DP { REAL dp[]; };
layout(std430, binding = 2) readonly buffer O { REAL o[]; };
layout(std430, binding = 3) readonly buffer GO { REAL go[]; };
layout(push_constant) uniform P { uint H, Lq, Lk, D, p_off, dp_off, o_off, go_off; float scale; } p;
void main() {
  uint r = flat_index();
  if (r >= p.H * p.Lq) return;
  uint h = r / p.Lq, i = r % p.Lq;
  uint ob = i * p.H * p.D + h * p.D;
  float dot = 0.0;
  for (uint d = 0u; d < p.D; ++d) dot += LOAD(o[p.o_off + ob + d]) * LOAD(go[p.go_off + ob + d]);
  for (uint j = 0u; j < p.Lk; ++j) {
    uint e = r * p.Lk + j;
    dp[p.dp_off + e] = STORE(p.scale * LOAD(prob[p.p_off + e]) * (LOAD(dp[p.dp_off + e]) - dot));
  }
}
