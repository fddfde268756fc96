#version 450
#extension GL_GOOGLE_include_directive : require
// GEMM with A and B read from storage buffers, for devices whose maxTexelBufferElements is too
// small for the operands.
layout(set = 0, binding = 0) readonly buffer AIn { vec4 A[]; };
layout(set = 0, binding = 1) readonly buffer BIn { vec4 B[]; };
#define FETCH_A(i) A[(i)]
#define FETCH_B(i) B[(i)]
#include "linalg_gemm_packed.glsl"
#include "linalg_gemm.glsl"
