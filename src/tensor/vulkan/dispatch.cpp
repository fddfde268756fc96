#include "dispatch.hpp"

#include "trafficloc/vk/vulkan_backend.hpp"
#include "vulkan_kernels.hpp"

namespace trafficloc::tensor::vulkan {

vk::Context& context_of(const Tensor& t) {
  auto* be = dynamic_cast<vk::VulkanBackend*>(&t.backend());
  TL_CHECK(be != nullptr, "vulkan kernels: tensor is not on a Vulkan backend");
  TL_CHECK(t.dtype() != DType::F64, "vulkan kernels: f64 is not supported on Vulkan");
  return be->context();
}

}  // namespace trafficloc::tensor::vulkan

namespace trafficloc::tensor::detail {
Kernels& vulkan_kernels() {
  static vulkan::VulkanKernels k;
  return k;
}
}  // namespace trafficloc::tensor::detail
