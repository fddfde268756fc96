// Shared by the nn/, match/ and optim/ kernels.
// Storage precision: every kernel reads and writes REAL through these macros, so an fp16
// storage variant (on devices with storageBuffer16BitAccess) changes only this file.
#ifndef NN_COMMON_GLSL
#define NN_COMMON_GLSL
#define REAL float
#define LOAD(v) float(v)
#define STORE(v) REAL(v)

// The specialization constant that carries the workgroup size the runtime chose for kernels
// declaring layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in; (vk::kLocalSizeXConstantId).
#define TL_LOCAL_SIZE_X_ID 100

// Flat invocation index for 1-D work laid out over a 2-D grid (x is capped at 65535 groups).
uint flat_index() {
  return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
}
#endif
