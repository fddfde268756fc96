# Tensors, the autograd tape and the op library (CPU kernels in cpu/, Vulkan kernels in vulkan/).
trafficloc_add_module(tensor
  SOURCES
    tensor.cpp
    arena.cpp
    flop_count.cpp
    autograd.cpp
    kernels.cpp
    shape_ops.cpp
    ops_elementwise.cpp
    ops_reduce.cpp
    ops_matmul.cpp
    ops_attention.cpp
    ops_conv.cpp
    ops_index.cpp
    ops_match.cpp
    optim.cpp
    cpu/gemm_f64.cpp
    cpu/elementwise.cpp
    cpu/reduce.cpp
    cpu/attention.cpp
    cpu/image.cpp
    cpu/index.cpp
    vulkan/dispatch.cpp
    vulkan/elementwise.cpp
    vulkan/reduce.cpp
    vulkan/attention.cpp
    vulkan/image.cpp
    vulkan/index.cpp
  PUBLIC_LIBS trafficloc::core
  PRIVATE_LIBS trafficloc::cpu trafficloc::vk Eigen3::Eigen)

# Push-constant block sizes of the shaders, from glslang's reflection; vulkan/dispatch.hpp
# checks every struct it records against them at compile time.
file(GLOB_RECURSE tensor_shader_files CONFIGURE_DEPENDS "${TRAFFICLOC_SHADER_DIR}/*.comp"
     "${TRAFFICLOC_SHADER_DIR}/*.glsl")
set(push_header "${CMAKE_CURRENT_BINARY_DIR}/generated/shader_push_constants.hpp")
add_custom_command(
  OUTPUT "${push_header}"
  COMMAND ${CMAKE_COMMAND} -DGLSLANG=${GLSLANG_VALIDATOR} -DSHADER_DIR=${TRAFFICLOC_SHADER_DIR}
          -DTARGET_ENV=${TRAFFICLOC_SPIRV_TARGET_ENV} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/reflect
          -DOUT=${push_header} -P "${TRAFFICLOC_SHADER_DIR}/push_constants.cmake"
  DEPENDS ${tensor_shader_files} "${TRAFFICLOC_SHADER_DIR}/push_constants.cmake"
  COMMENT "Reflecting shader push-constant blocks"
  VERBATIM)
target_sources(trafficloc_tensor PRIVATE "${push_header}")
target_include_directories(trafficloc_tensor PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
