#pragma once
// Fills DeviceInfo from a physical device; finds the compute queue family.
#include "trafficloc/vk/device_info.hpp"
#include "vk/loader.hpp"

namespace trafficloc::vk {

DeviceInfo query_device(VkPhysicalDevice pd, uint32_t index);
// A queue family with compute; prefers one with graphics too (timestamps are more common there).
// Returns UINT32_MAX when the device has none.
uint32_t find_compute_queue_family(VkPhysicalDevice pd);

}  // namespace trafficloc::vk
