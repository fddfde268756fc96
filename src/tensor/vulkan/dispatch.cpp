#include "dispatch.hpp"

#include "host_fallback.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"
#include "vulkan_kernels.hpp"

namespace trafficloc::tensor::vulkan {

vk::Context& context_of(const Tensor& t) {
  auto* be = dynamic_cast<vk::VulkanBackend*>(&t.backend());
  TL_CHECK(be != nullptr, "vulkan kernels: tensor is not on a Vulkan backend");
  TL_CHECK(t.dtype() != DType::F64, "vulkan kernels: f64 is not supported on Vulkan");
  return be->context();
}

std::size_t binding_alignment(const Tensor& t, bool texel) {
  const vk::DeviceInfo& info = context_of(t).device();
  const uint64_t a = texel ? std::max<uint64_t>(16, info.min_texel_buffer_offset_alignment)
                           : info.min_storage_buffer_offset_alignment;
  return static_cast<std::size_t>(std::max<uint64_t>(a, t.element_bytes()));
}

Backend& host_backend() {
  static cpu::CpuBackend backend(1);
  return backend;
}

void count_host_fallback(const Tensor& any) { context_of(any).count_host_fallback(); }

}  // namespace trafficloc::tensor::vulkan

namespace trafficloc::tensor::detail {
Kernels& vulkan_kernels() {
  static vulkan::VulkanKernels k;
  return k;
}
}  // namespace trafficloc::tensor::detail
