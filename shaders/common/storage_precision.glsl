// The storage type of real tensors, included by every shader (see nn_common.glsl). LOAD and
// STORE convert between it and the fp32 that kernels compute in.
#ifndef STORAGE_PRECISION_GLSL
#define STORAGE_PRECISION_GLSL
#ifdef TL_FP16
#extension GL_EXT_shader_16bit_storage : require
#define REAL float16_t
#define REAL4 f16vec4
#define LOAD(v) float(v)
#define LOAD4(v) vec4(v)
#define STORE(v) float16_t(v)
#define STORE4(v) f16vec4(v)
#else
#define REAL float
#define REAL4 vec4
#define LOAD(v) float(v)
#define LOAD4(v) vec4(v)
#define STORE(v) float(v)
#define STORE4(v) vec4(v)
#endif
#endif
