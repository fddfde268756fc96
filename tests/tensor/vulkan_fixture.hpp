#pragma once
// One Vulkan backend shared by the tests of a process (pipelines are built once).
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::tensor::testing {

inline vk::VulkanBackend& shared_vulkan() {
  static vk::VulkanBackend backend;
  return backend;
}

}  // namespace trafficloc::tensor::testing
