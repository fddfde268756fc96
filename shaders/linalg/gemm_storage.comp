#version 450
#extension GL_GOOGLE_include_directive : require
#include "storage_precision.glsl"
// GEMM with A and B read from storage buffers, for devices whose maxTexelBufferElements is too
// small for the operands.
layout(set = 0, binding = 0) readonly buffer AIn { REAL4 A[]; };
layout(set = 0, binding = 1) readonly buffer BIn { REAL4 B[]; };
#define FETCH_A(i) LOAD4(A[(i)])
#define FETCH_B(i) LOAD4(B[(i)])
#include "linalg_gemm_packed.glsl"
#include "linalg_gemm.glsl"
