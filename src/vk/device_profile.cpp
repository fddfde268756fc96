#include "trafficloc/vk/device_profile.hpp"

#include <algorithm>
#include <cstdlib>

#include "trafficloc/vk/error.hpp"

namespace trafficloc::vk {

namespace {

// The limits every Vulkan 1.2 implementation must offer (the specification's "Required
// Limits" table), and no fp16 (shaderFloat16 and storageBuffer16BitAccess are optional).
DeviceProfile vulkan_minimum() {
  DeviceProfile p;
  p.name = "vulkan-minimum";
  p.description = "the least every Vulkan 1.2 device offers (the specification's required limits)";
  p.max_workgroup_invocations = 128;
  p.max_workgroup_size[0] = 128;
  p.max_workgroup_size[1] = 128;
  p.max_workgroup_size[2] = 64;
  std::fill(std::begin(p.max_workgroup_count), std::end(p.max_workgroup_count), 65535u);
  p.max_shared_memory_bytes = 16384;
  p.max_push_constants_bytes = 128;
  p.max_storage_buffer_range = uint64_t(1) << 27;
  p.max_texel_buffer_elements = 65536;
  p.max_storage_buffers_per_stage = 4;
  p.max_sampled_per_stage = 16;
  p.max_resources_per_stage = 128;
  p.min_storage_buffer_offset_alignment = 256;
  p.min_texel_buffer_offset_alignment = 256;
  p.max_memory_allocation_size = uint64_t(1) << 30;
  p.float16 = false;
  p.storage_16bit = false;
  return p;
}

// The embedded GPUs below: the limits their Mesa Vulkan drivers report (Mesa d8e524cd,
// 2025-12-30; file and line of each value in docs/device_profiles.md). 0 leaves a limit to
// the device where the driver reads it from the hardware.

// Broadcom VideoCore VI / VII (Raspberry Pi 4 and 5), v3dv; the same on V3D 4.2 and 7.1.
DeviceProfile raspberry_pi_v3d() {
  DeviceProfile p;
  p.name = "raspberry-pi-v3d";
  p.description = "Broadcom V3D 4.2 / 7.1 (Raspberry Pi 4 and 5), Mesa v3dv";
  p.max_workgroup_invocations = 256;
  std::fill(std::begin(p.max_workgroup_size), std::end(p.max_workgroup_size), 256u);
  std::fill(std::begin(p.max_workgroup_count), std::end(p.max_workgroup_count), 65535u);
  p.max_shared_memory_bytes = 16384;
  p.max_push_constants_bytes = 128;
  p.max_storage_buffer_range = uint64_t(1) << 30;
  p.max_texel_buffer_elements = uint64_t(1) << 28;
  p.max_storage_buffers_per_stage = 8;
  p.max_sampled_per_stage = 16;
  p.max_resources_per_stage = 128;
  p.min_storage_buffer_offset_alignment = 32;
  p.min_texel_buffer_offset_alignment = 64;
  p.max_memory_allocation_size = uint64_t(1) << 30;
  p.float16 = false;
  p.storage_16bit = true;
  return p;
}

// Qualcomm Adreno 615-640 and 680, turnip: fp16 arithmetic but no 16-bit storage buffers.
DeviceProfile adreno_6xx() {
  DeviceProfile p;
  p.name = "adreno-6xx";
  p.description = "Qualcomm Adreno 615-640 / 680, Mesa turnip (fp16 arithmetic, no 16-bit storage)";
  p.max_workgroup_invocations = 2048;
  std::fill(std::begin(p.max_workgroup_size), std::end(p.max_workgroup_size), 1024u);
  std::fill(std::begin(p.max_workgroup_count), std::end(p.max_workgroup_count), 65535u);
  p.max_shared_memory_bytes = 32768;
  p.max_push_constants_bytes = 256;
  p.max_storage_buffer_range = uint64_t(1) << 27;
  p.max_texel_buffer_elements = uint64_t(1) << 27;
  p.max_storage_buffers_per_stage = 1u << 24;
  p.max_sampled_per_stage = 1u << 24;
  p.max_resources_per_stage = 1u << 24;
  p.min_storage_buffer_offset_alignment = 4;
  p.min_texel_buffer_offset_alignment = 64;
  p.max_memory_allocation_size = 0xffffffffull;
  p.float16 = true;
  p.storage_16bit = false;
  return p;
}

// Qualcomm Adreno 702, turnip: the smallest Adreno (512 invocations, 16 KiB shared memory).
DeviceProfile adreno_702() {
  DeviceProfile p = adreno_6xx();
  p.name = "adreno-702";
  p.description = "Qualcomm Adreno 702, Mesa turnip (512 invocations, 16 KiB shared memory)";
  p.max_workgroup_invocations = 512;
  p.max_workgroup_size[0] = p.max_workgroup_size[1] = 512;
  p.max_workgroup_size[2] = 64;
  p.max_shared_memory_bytes = 16384;
  p.storage_16bit = true;
  return p;
}

// Arm Mali-G610 (Valhall v10), panvk. Workgroup invocations and sizes come from a hardware
// register through the kernel (no constant in the driver): left to the device.
DeviceProfile mali_g610() {
  DeviceProfile p;
  p.name = "mali-g610";
  p.description = "Arm Mali-G610 / G310 / G510 / G710 (Valhall v10), Mesa panvk";
  std::fill(std::begin(p.max_workgroup_count), std::end(p.max_workgroup_count), 65535u);
  p.max_shared_memory_bytes = 32768;
  p.max_push_constants_bytes = 256;
  p.max_storage_buffer_range = 0xffffffffull;
  p.max_texel_buffer_elements = uint64_t(1) << 27;
  p.max_storage_buffers_per_stage = 1u << 20;
  p.max_sampled_per_stage = 1u << 20;
  p.max_resources_per_stage = 5 * (1u << 20) + 9;
  p.min_storage_buffer_offset_alignment = 4;
  p.min_texel_buffer_offset_alignment = 64;
  p.max_memory_allocation_size = 0xffffffffull;
  p.float16 = true;
  p.storage_16bit = true;
  return p;
}

// Imagination PowerVR Rogue, Mesa pvr: the specification's minimum, fewer resources per stage.
DeviceProfile powervr_rogue() {
  DeviceProfile p = vulkan_minimum();
  p.name = "powervr-rogue";
  p.description = "Imagination PowerVR Rogue, Mesa pvr (the required minimum, 44 resources per stage)";
  p.max_resources_per_stage = 44;
  p.min_storage_buffer_offset_alignment = 4;
  p.min_texel_buffer_offset_alignment = 16;
  return p;
}

template <class T>
void cap(T& value, T limit) {
  if (limit != 0) value = std::min(value, limit);
}
template <class T>
void raise(T& value, T at_least) {
  value = std::max(value, at_least);
}

}  // namespace

const std::vector<DeviceProfile>& device_profiles() {
  static const std::vector<DeviceProfile> profiles = {vulkan_minimum(), raspberry_pi_v3d(), adreno_6xx(),
                                                      adreno_702(), mali_g610(), powervr_rogue()};
  return profiles;
}

const DeviceProfile& find_device_profile(const std::string& name) {
  std::string names;
  for (const DeviceProfile& p : device_profiles()) {
    if (p.name == name) return p;
    names += (names.empty() ? "" : ", ") + p.name;
  }
  throw VulkanError("no device profile named '" + name + "' (available: " + names + ")");
}

std::string device_profile_from_env() {
  const char* v = std::getenv("TRAFFICLOC_DEVICE_PROFILE");
  return v ? std::string(v) : std::string();
}

DeviceInfo apply_profile(DeviceInfo d, const DeviceProfile& p) {
  cap(d.max_workgroup_invocations, p.max_workgroup_invocations);
  for (int i = 0; i < 3; ++i) {
    cap(d.max_workgroup_size[i], p.max_workgroup_size[i]);
    cap(d.max_workgroup_count[i], p.max_workgroup_count[i]);
  }
  cap(d.max_shared_memory_bytes, p.max_shared_memory_bytes);
  cap(d.max_push_constants_bytes, p.max_push_constants_bytes);
  cap(d.max_storage_buffer_range, p.max_storage_buffer_range);
  cap(d.max_texel_buffer_elements, p.max_texel_buffer_elements);
  cap(d.max_storage_buffers_per_stage, p.max_storage_buffers_per_stage);
  cap(d.max_sampled_per_stage, p.max_sampled_per_stage);
  cap(d.max_resources_per_stage, p.max_resources_per_stage);
  raise(d.min_storage_buffer_offset_alignment, p.min_storage_buffer_offset_alignment);
  raise(d.min_texel_buffer_offset_alignment, p.min_texel_buffer_offset_alignment);
  cap(d.max_memory_allocation_size, p.max_memory_allocation_size);
  d.shader_float16 = d.shader_float16 && p.float16;
  d.storage_buffer_16bit = d.storage_buffer_16bit && p.storage_16bit;
  d.profile = p.name;
  return d;
}

}  // namespace trafficloc::vk
