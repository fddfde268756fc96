// Shared by the nn/, match/ and optim/ kernels.
// Storage precision: every kernel reads and writes its real buffers as REAL (REAL4 for vec4
// loads) through LOAD / STORE, and computes in fp32. The build compiles each shader a second
// time with TL_FP16 (registry name "<name>.f16"), where REAL is float16_t: fp16 storage on
// devices with storageBuffer16BitAccess, without needing fp16 arithmetic (shaderFloat16).
#ifndef NN_COMMON_GLSL
#define NN_COMMON_GLSL
#include "storage_precision.glsl"

// The specialization constant that carries the workgroup size the runtime chose for kernels
// declaring layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in; (vk::kLocalSizeXConstantId).
#define TL_LOCAL_SIZE_X_ID 100

// Flat invocation index for 1-D work laid out over a 2-D grid (x is capped at 65535 groups).
uint flat_index() {
  return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
}
#endif
