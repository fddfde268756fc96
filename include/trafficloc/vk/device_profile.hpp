#pragma once
// Device profiles: named sets of caps on the limits the runtime plans with, so that a generous
// device (lavapipe, a desktop GPU) behaves like a weaker one. Every kernel choice, workgroup
// size, descriptor count and binding range follows the capped DeviceInfo, so running the test
// suite under `vulkan-minimum` checks that the runtime works on every legal Vulkan 1.2 device.
//
// Chosen by ContextOptions::device_profile, else the TRAFFICLOC_DEVICE_PROFILE environment
// variable (the CLI's --device-profile sets the former). The numbers and their sources are in
// docs/device_profiles.md.
#include <cstdint>
#include <string>
#include <vector>

#include "trafficloc/vk/device_info.hpp"

namespace trafficloc::vk {

// A cap of 0 leaves that limit as the device reports it. Alignments are raised, never lowered.
struct DeviceProfile {
  std::string name;
  std::string description;
  uint32_t max_workgroup_invocations = 0;
  uint32_t max_workgroup_size[3] = {0, 0, 0};
  uint32_t max_workgroup_count[3] = {0, 0, 0};
  uint32_t max_shared_memory_bytes = 0;
  uint32_t max_push_constants_bytes = 0;
  uint64_t max_storage_buffer_range = 0;
  uint64_t max_texel_buffer_elements = 0;
  uint32_t max_storage_buffers_per_stage = 0;
  uint32_t max_sampled_per_stage = 0;
  uint32_t max_resources_per_stage = 0;
  uint64_t min_storage_buffer_offset_alignment = 0;
  uint64_t min_texel_buffer_offset_alignment = 0;
  uint64_t max_memory_allocation_size = 0;
  bool float16 = true;        // false: shaderFloat16 reported off
  bool storage_16bit = true;  // false: storageBuffer16BitAccess reported off
};

// The built-in profiles, `vulkan-minimum` first.
const std::vector<DeviceProfile>& device_profiles();
// The profile of that name; throws VulkanError listing the names when there is none.
const DeviceProfile& find_device_profile(const std::string& name);
// The profile to use when none is given explicitly: TRAFFICLOC_DEVICE_PROFILE, or empty.
std::string device_profile_from_env();

// The device's limits with the profile's caps applied (and `profile` set to its name).
DeviceInfo apply_profile(DeviceInfo device, const DeviceProfile& profile);

}  // namespace trafficloc::vk
