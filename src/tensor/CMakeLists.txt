# Tensors, the autograd tape and the op library (CPU kernels in cpu/, Vulkan kernels in vulkan/).
trafficloc_add_module(tensor
  SOURCES
    tensor.cpp
    arena.cpp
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
  PRIVATE_LIBS trafficloc::cpu trafficloc::vk Eigen3::Eigen OpenMP::OpenMP_CXX)
