#pragma once
// The Vulkan implementation of the kernels: one compute shader dispatch (or a few) each.
#include "../kernels.hpp"

namespace trafficloc::tensor::vulkan {

using detail::AdamStep;
using detail::BinaryOp;
using detail::ReduceOp;
using detail::UnaryOp;

class VulkanKernels final : public detail::Kernels {
 public:
  // Every kernel of kernel_list.inc, and the optional ones this backend has.
#define TL_KERNEL(name, params) void name params override;
#define TL_KERNEL_OPTIONAL(name, params, cpu, vulkan) TL_KERNEL_WHEN(vulkan, bool name params override;)
#include "../kernel_list.inc"
#undef TL_KERNEL
#undef TL_KERNEL_OPTIONAL
};

}  // namespace trafficloc::tensor::vulkan
