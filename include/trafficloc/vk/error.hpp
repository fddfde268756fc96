#pragma once
// Every VkResult is checked; a failure throws VulkanError naming the call and the result.
#include <string>

#include "trafficloc/core/error.hpp"

namespace trafficloc::vk {

class VulkanError : public ::trafficloc::Error {
 public:
  using ::trafficloc::Error::Error;
};

// "VK_ERROR_OUT_OF_DEVICE_MEMORY" for a VkResult value.
const char* result_name(int result);

}  // namespace trafficloc::vk
