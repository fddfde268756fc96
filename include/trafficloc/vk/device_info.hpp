#pragma once
// What trafficloc knows about one Vulkan physical device, for `trafficloc devices` and for
// choosing kernel variants.
#include <cstdint>
#include <string>
#include <vector>

namespace trafficloc::vk {

enum class DeviceType { Other, IntegratedGpu, DiscreteGpu, VirtualGpu, Cpu };
const char* to_string(DeviceType t);

struct MemoryHeapInfo {
  uint64_t size_bytes = 0;
  bool device_local = false;
  bool host_visible = false;  // some memory type of this heap is host-visible
};

struct DeviceInfo {
  uint32_t index = 0;  // position in vkEnumeratePhysicalDevices
  std::string name;
  DeviceType type = DeviceType::Other;
  std::string driver_name, driver_info;
  uint32_t vendor_id = 0, device_id = 0;
  uint32_t api_version = 0;  // VK_MAKE_API_VERSION encoded
  std::string api_version_string() const;
  std::vector<MemoryHeapInfo> heaps;
  bool unified_memory = false;  // a device-local memory type is also host-visible and coherent
  uint32_t subgroup_size = 0;
  bool shader_float16 = false, storage_buffer_16bit = false, shader_int8 = false;
  bool timestamps = false;  // compute queue supports timestamp queries
  float timestamp_period_ns = 0;
  // Limits that matter for compute.
  uint32_t max_workgroup_invocations = 0;
  uint32_t max_workgroup_size[3] = {0, 0, 0};
  uint32_t max_workgroup_count[3] = {0, 0, 0};
  uint32_t max_shared_memory_bytes = 0;
  uint32_t max_push_constants_bytes = 0;
  uint64_t max_storage_buffer_range = 0;
  uint64_t max_texel_buffer_elements = 0;
  uint64_t min_storage_buffer_offset_alignment = 0;
  uint64_t min_texel_buffer_offset_alignment = 0;
  uint64_t max_memory_allocation_size = 0;
  // Descriptors one compute shader may bind: storage buffers, and uniform texel buffers (which
  // count against maxPerStageDescriptorSampledImages), and all resources together.
  uint32_t max_storage_buffers_per_stage = 0;
  uint32_t max_sampled_per_stage = 0;
  uint32_t max_resources_per_stage = 0;
  // The device profile whose caps were applied to the limits above (empty: none); see
  // device_profile.hpp.
  std::string profile;
  std::string uuid;  // pipelineCacheUUID as hex, keys the pipeline cache file
};

// All devices the loader reports. Throws vk::VulkanError when no loader or no instance.
std::vector<DeviceInfo> list_devices();

// Index of the device to use: `selector` is an index ("0") or a case-insensitive name
// substring ("llvmpipe"); empty means TRAFFICLOC_DEVICE, then the default order
// (discrete, integrated, virtual, CPU). Throws vk::VulkanError naming the available devices
// when nothing matches.
uint32_t choose_device(const std::vector<DeviceInfo>& devices, const std::string& selector);

}  // namespace trafficloc::vk
