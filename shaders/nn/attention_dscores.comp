#version 450
#extension GL_GOOGLE_include_directive : require
// Attention backward, step 2. mode 0, one (head, query) row per invocation:
// rowdot[r] = <dO, O> of that row (o, go: (Lq, H*D)). mode 1, x: key, workgroup y: row:
// dp = scale * p * (dp - rowdot).
#include "nn_common.glsl"
layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;
// A specialization constant, not a push constant: CPU devices (lavapipe) would run both sides
// of the branch for every invocation.
layout(constant_id = 0) const uint MODE = 0;
layout(std430, binding = 0) readonly buffer Pr { REAL prob[]; };
layout(std430, binding = 1) buffer DP { REAL dp[]; };
layout(std430, binding = 2) readonly buffer O { REAL o[]; };
layout(std430, binding = 3) readonly buffer GO { REAL go[]; };
layout(std430, binding = 4) buffer RD { REAL rowdot[]; };
layout(push_constant) uniform P { uint H, Lq, Lk, D, p_off, dp_off, o_off, go_off, rd_off; float scale; } p;
void main() {
  if (MODE == 0u) {
    uint r = flat_index();
    if (r >= p.H * p.Lq) return;
    uint h = r / p.Lq, i = r % p.Lq;
    uint ob = i * p.H * p.D + h * p.D;
    float dot = 0.0;
    for (uint d = 0u; d < p.D; ++d) dot += LOAD(o[p.o_off + ob + d]) * LOAD(go[p.go_off + ob + d]);
    rowdot[p.rd_off + r] = STORE(dot);
    return;
  }
  uint j = gl_GlobalInvocationID.x, r = gl_WorkGroupID.y + gl_WorkGroupID.z * gl_NumWorkGroups.y;
  if (j >= p.Lk || r >= p.H * p.Lq) return;
  uint e = r * p.Lk + j;
  dp[p.dp_off + e] = STORE(p.scale * LOAD(prob[p.p_off + e]) * (LOAD(dp[p.dp_off + e]) - LOAD(rowdot[p.rd_off + r])));
}
