#pragma once
// The tensor library in one include.
//
//   cpu::CpuBackend cpu;  vk::VulkanBackend gpu;            // any trafficloc::Backend
//   Tensor x = Tensor::from_host(gpu, {B, L, C}, values);     // fp32 on the device
//   Tensor w = Tensor::from_host(gpu, {C, C}, init).requires_grad_();   // a parameter
//   Arena arena(gpu);                                         // reuse step memory (optional)
//   Tensor y = gelu(linear(x, w));                            // recorded on the tape
//   std::vector<float> h = y.to_host();                       // host loss with Eigen ...
//   backward({{y, Tensor::from_host(gpu, y.shape(), dloss_dy)}});   // ... seeded back
//   w.grad();                                                 // accumulated gradient
//   { NoGradGuard ng; y = gelu(linear(x, w)); }               // inference: nothing recorded
//
// Ops queue their kernels without waiting: a forward (or backward) is one command buffer on
// Vulkan until something is downloaded. fp64 tensors exist on the CPU backend only (the
// finite-difference reference); index tensors are i32.
#include "trafficloc/tensor/attention.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/conv.hpp"
#include "trafficloc/tensor/elementwise.hpp"
#include "trafficloc/tensor/flop_count.hpp"
#include "trafficloc/tensor/index.hpp"
#include "trafficloc/tensor/match.hpp"
#include "trafficloc/tensor/matmul.hpp"
#include "trafficloc/tensor/norm.hpp"
#include "trafficloc/tensor/reduce.hpp"
#include "trafficloc/tensor/shape_ops.hpp"
#include "trafficloc/tensor/softmax.hpp"
#include "trafficloc/tensor/tensor.hpp"
#include "trafficloc/tensor/optim.hpp"
#include "trafficloc/tensor/arena.hpp"
