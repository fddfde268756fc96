#include "trafficloc/vk/vulkan_backend.hpp"

#include "trafficloc/core/error.hpp"

namespace trafficloc::vk {

VulkanBackend::VulkanBackend(const ContextOptions& options) : context_(std::make_unique<Context>(options)) {}

VulkanBackend::~VulkanBackend() {
  try {
    context_->finish();
  } catch (...) {
    // Destructors must not throw; a lost device is reported by the call that saw it.
  }
}

std::string VulkanBackend::name() const { return "vulkan: " + context_->device().name; }

bool VulkanBackend::prefers_f16_storage() const {
  const DeviceInfo& d = context_->device();
  return d.storage_buffer_16bit && (d.type != DeviceType::Cpu || !d.profile.empty());
}

BufferPtr VulkanBackend::allocate(std::size_t bytes) { return context_->allocate(bytes, *this); }

void VulkanBackend::upload(const BufferSlice& dst, const void* src, std::size_t bytes) {
  context_->upload(dst, src, bytes);
}

void VulkanBackend::download(const BufferSlice& src, void* dst, std::size_t bytes) {
  context_->download(src, dst, bytes);
}

void VulkanBackend::flush() { context_->flush(); }
void VulkanBackend::finish() { context_->finish(); }

}  // namespace trafficloc::vk
