#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "trafficloc/vk/error.hpp"
#include "vk/device_query.hpp"
#include "vk/instance.hpp"

namespace trafficloc::vk {

const char* to_string(DeviceType t) {
  switch (t) {
    case DeviceType::IntegratedGpu: return "integrated GPU";
    case DeviceType::DiscreteGpu: return "discrete GPU";
    case DeviceType::VirtualGpu: return "virtual GPU";
    case DeviceType::Cpu: return "CPU";
    default: return "other";
  }
}

std::string DeviceInfo::api_version_string() const {
  return std::to_string(VK_API_VERSION_MAJOR(api_version)) + "." +
         std::to_string(VK_API_VERSION_MINOR(api_version)) + "." +
         std::to_string(VK_API_VERSION_PATCH(api_version));
}

uint32_t find_compute_queue_family(VkPhysicalDevice pd) {
  uint32_t n = 0;
  api().vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  api().vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
  uint32_t best = UINT32_MAX;
  for (uint32_t i = 0; i < n; ++i) {
    if (!(families[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
    if (best == UINT32_MAX || (families[i].timestampValidBits && !families[best].timestampValidBits))
      best = i;
  }
  return best;
}

DeviceInfo query_device(VkPhysicalDevice pd, uint32_t index) {
  VkPhysicalDeviceDriverProperties driver{};
  driver.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES;
  VkPhysicalDeviceSubgroupProperties subgroup{};
  subgroup.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES;
  subgroup.pNext = &driver;
  VkPhysicalDeviceProperties2 props2{};
  props2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
  props2.pNext = &subgroup;
  api().vkGetPhysicalDeviceProperties2(pd, &props2);
  const VkPhysicalDeviceProperties& p = props2.properties;
  const VkPhysicalDeviceLimits& lim = p.limits;

  VkPhysicalDeviceVulkan12Features f12{};
  f12.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES;
  VkPhysicalDeviceVulkan11Features f11{};
  f11.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES;
  f11.pNext = &f12;
  VkPhysicalDeviceFeatures2 feats{};
  feats.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2;
  feats.pNext = &f11;
  api().vkGetPhysicalDeviceFeatures2(pd, &feats);

  DeviceInfo d;
  d.index = index;
  d.name = p.deviceName;
  switch (p.deviceType) {
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: d.type = DeviceType::IntegratedGpu; break;
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: d.type = DeviceType::DiscreteGpu; break;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: d.type = DeviceType::VirtualGpu; break;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: d.type = DeviceType::Cpu; break;
    default: d.type = DeviceType::Other;
  }
  d.driver_name = driver.driverName;
  d.driver_info = driver.driverInfo;
  d.vendor_id = p.vendorID;
  d.device_id = p.deviceID;
  d.api_version = p.apiVersion;
  d.subgroup_size = subgroup.subgroupSize;
  d.shader_float16 = f12.shaderFloat16;
  d.storage_buffer_16bit = f11.storageBuffer16BitAccess;
  d.shader_int8 = f12.shaderInt8;
  d.max_workgroup_invocations = lim.maxComputeWorkGroupInvocations;
  for (int i = 0; i < 3; ++i) {
    d.max_workgroup_size[i] = lim.maxComputeWorkGroupSize[i];
    d.max_workgroup_count[i] = lim.maxComputeWorkGroupCount[i];
  }
  d.max_shared_memory_bytes = lim.maxComputeSharedMemorySize;
  d.max_push_constants_bytes = lim.maxPushConstantsSize;
  d.max_storage_buffer_range = lim.maxStorageBufferRange;
  d.max_texel_buffer_elements = lim.maxTexelBufferElements;
  d.min_storage_buffer_offset_alignment = lim.minStorageBufferOffsetAlignment;
  d.min_texel_buffer_offset_alignment = lim.minTexelBufferOffsetAlignment;
  d.timestamp_period_ns = lim.timestampPeriod;
  d.max_storage_buffers_per_stage = lim.maxPerStageDescriptorStorageBuffers;
  d.max_sampled_per_stage = lim.maxPerStageDescriptorSampledImages;
  d.max_resources_per_stage = lim.maxPerStageResources;

  VkPhysicalDeviceMaintenance3Properties m3{};
  m3.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES;
  VkPhysicalDeviceProperties2 props_m3{};
  props_m3.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
  props_m3.pNext = &m3;
  api().vkGetPhysicalDeviceProperties2(pd, &props_m3);
  d.max_memory_allocation_size = m3.maxMemoryAllocationSize;

  char uuid[2 * VK_UUID_SIZE + 1];
  for (uint32_t i = 0; i < VK_UUID_SIZE; ++i) std::snprintf(uuid + 2 * i, 3, "%02x", p.pipelineCacheUUID[i]);
  d.uuid = uuid;

  VkPhysicalDeviceMemoryProperties mem{};
  api().vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  d.heaps.resize(mem.memoryHeapCount);
  for (uint32_t i = 0; i < mem.memoryHeapCount; ++i) {
    d.heaps[i].size_bytes = mem.memoryHeaps[i].size;
    d.heaps[i].device_local = mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT;
  }
  const VkMemoryPropertyFlags unified = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT |
                                        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                        VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  for (uint32_t i = 0; i < mem.memoryTypeCount; ++i) {
    const auto& t = mem.memoryTypes[i];
    if (t.propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) d.heaps[t.heapIndex].host_visible = true;
    // Only integrated/CPU devices count as unified: a discrete GPU's small host-visible
    // device-local window (resizable BAR) is slow to read from the host.
    if ((t.propertyFlags & unified) == unified &&
        (d.type == DeviceType::IntegratedGpu || d.type == DeviceType::Cpu))
      d.unified_memory = true;
  }

  const uint32_t qf = find_compute_queue_family(pd);
  if (qf != UINT32_MAX) {
    uint32_t n = 0;
    api().vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    api().vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
    d.timestamps = families[qf].timestampValidBits > 0 && lim.timestampPeriod > 0;
  }
  return d;
}

std::vector<DeviceInfo> list_devices() {
  Instance instance(/*validation=*/false);
  std::vector<DeviceInfo> out;
  auto pds = instance.physical_devices();
  for (uint32_t i = 0; i < pds.size(); ++i) out.push_back(query_device(pds[i], i));
  return out;
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int type_rank(DeviceType t) {
  switch (t) {
    case DeviceType::DiscreteGpu: return 0;
    case DeviceType::IntegratedGpu: return 1;
    case DeviceType::VirtualGpu: return 2;
    case DeviceType::Cpu: return 3;
    default: return 4;
  }
}

std::string device_list(const std::vector<DeviceInfo>& devices) {
  std::ostringstream os;
  for (size_t i = 0; i < devices.size(); ++i)
    os << (i ? ", " : "") << devices[i].index << ": " << devices[i].name;
  return devices.empty() ? std::string("none") : os.str();
}

}  // namespace

uint32_t choose_device(const std::vector<DeviceInfo>& devices, const std::string& selector_in) {
  if (devices.empty())
    throw VulkanError("no Vulkan device found (install mesa-vulkan-drivers for the lavapipe CPU device)");
  std::string selector = selector_in;
  if (selector.empty())
    if (const char* env = std::getenv("TRAFFICLOC_DEVICE")) selector = env;
  if (selector.empty()) {
    auto best = std::min_element(devices.begin(), devices.end(), [](const auto& a, const auto& b) {
      return type_rank(a.type) < type_rank(b.type);
    });
    return best->index;
  }
  const bool numeric = std::all_of(selector.begin(), selector.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
  if (numeric) {
    const unsigned long idx = std::strtoul(selector.c_str(), nullptr, 10);
    for (const auto& d : devices)
      if (d.index == idx) return d.index;
    throw VulkanError("no Vulkan device with index " + selector + " (available: " + device_list(devices) + ")");
  }
  for (const auto& d : devices)
    if (lower(d.name).find(lower(selector)) != std::string::npos) return d.index;
  throw VulkanError("no Vulkan device matches '" + selector + "' (available: " + device_list(devices) + ")");
}

}  // namespace trafficloc::vk
