#pragma once
// The CPU implementation of the kernels: templated C++ (fp32 and fp64), parallel_for over rows.
#include "../kernels.hpp"

namespace trafficloc::tensor::cpu {

using detail::AdamStep;
using detail::BinaryOp;
using detail::ReduceOp;
using detail::UnaryOp;

class CpuKernels final : public detail::Kernels {
 public:
  // Every kernel of kernel_list.inc, and the optional ones this backend has.
#define TL_KERNEL(name, params) void name params override;
#define TL_KERNEL_OPTIONAL(name, params, cpu, vulkan) TL_KERNEL_WHEN(cpu, bool name params override;)
#include "../kernel_list.inc"
#undef TL_KERNEL
#undef TL_KERNEL_OPTIONAL
};

}  // namespace trafficloc::tensor::cpu
