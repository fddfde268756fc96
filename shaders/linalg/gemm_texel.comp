#version 450
#extension GL_GOOGLE_include_directive : require
// GEMM with A and B read through RGBA32F (RGBA16F for fp16 storage) uniform texel buffers
// (fastest on lavapipe); texelFetch returns fp32 whatever the format.
layout(set = 0, binding = 0) uniform samplerBuffer A;
layout(set = 0, binding = 1) uniform samplerBuffer B;
#define FETCH_A(i) texelFetch(A, (i))
#define FETCH_B(i) texelFetch(B, (i))
#include "linalg_gemm_packed.glsl"
#include "linalg_gemm.glsl"
