#include "vk/loader.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include "trafficloc/vk/error.hpp"

namespace trafficloc::vk {

namespace {
Api g_api;
std::once_flag g_once;
std::string g_load_error;
}  // namespace

Api& api() { return g_api; }

Api& load_global_api() {
  std::call_once(g_once, [] {
    // TRAFFICLOC_VULKAN_LOADER names a loader in a non-standard place (some edge images).
    std::vector<std::string> names = {"libvulkan.so.1", "libvulkan.so"};
    if (const char* custom = std::getenv("TRAFFICLOC_VULKAN_LOADER"); custom && *custom) names = {custom};
    void* lib = nullptr;
    for (const auto& name : names) {
      lib = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (lib) break;
    }
    if (!lib) {
      g_load_error = "no Vulkan loader found (" + names.front() +
                     "): install libvulkan1 and a driver (mesa-vulkan-drivers provides the lavapipe "
                     "CPU device), or use the CPU backend";
      return;
    }
    g_api.vkGetInstanceProcAddr =
        reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(lib, "vkGetInstanceProcAddr"));
    if (!g_api.vkGetInstanceProcAddr) {
      g_load_error = "the Vulkan loader has no vkGetInstanceProcAddr";
      return;
    }
#define TRAFFICLOC_VK_LOAD_GLOBAL(name) \
  g_api.name = reinterpret_cast<PFN_##name>(g_api.vkGetInstanceProcAddr(nullptr, #name));
    TRAFFICLOC_VK_GLOBAL_FUNCTIONS(TRAFFICLOC_VK_LOAD_GLOBAL)
#undef TRAFFICLOC_VK_LOAD_GLOBAL
    g_api.vkEnumerateInstanceVersion = reinterpret_cast<PFN_vkEnumerateInstanceVersion>(
        g_api.vkGetInstanceProcAddr(nullptr, "vkEnumerateInstanceVersion"));
    if (!g_api.vkCreateInstance) g_load_error = "the Vulkan loader has no vkCreateInstance";
  });
  if (!g_load_error.empty()) throw VulkanError(g_load_error);
  return g_api;
}

void load_instance_api(VkInstance instance) {
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
#define TRAFFICLOC_VK_LOAD_INSTANCE(name)                                                    \
  if (auto fn = reinterpret_cast<PFN_##name>(g_api.vkGetInstanceProcAddr(instance, #name))) \
    g_api.name = fn;
  TRAFFICLOC_VK_INSTANCE_FUNCTIONS(TRAFFICLOC_VK_LOAD_INSTANCE)
#undef TRAFFICLOC_VK_LOAD_INSTANCE
}

const char* result_name(int r) {
  switch (static_cast<VkResult>(r)) {
#define TRAFFICLOC_VK_RESULT(x) \
  case x:                       \
    return #x;
    TRAFFICLOC_VK_RESULT(VK_SUCCESS)
    TRAFFICLOC_VK_RESULT(VK_NOT_READY)
    TRAFFICLOC_VK_RESULT(VK_TIMEOUT)
    TRAFFICLOC_VK_RESULT(VK_INCOMPLETE)
    TRAFFICLOC_VK_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
    TRAFFICLOC_VK_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    TRAFFICLOC_VK_RESULT(VK_ERROR_INITIALIZATION_FAILED)
    TRAFFICLOC_VK_RESULT(VK_ERROR_DEVICE_LOST)
    TRAFFICLOC_VK_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
    TRAFFICLOC_VK_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
    TRAFFICLOC_VK_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
    TRAFFICLOC_VK_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
    TRAFFICLOC_VK_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
    TRAFFICLOC_VK_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
    TRAFFICLOC_VK_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
    TRAFFICLOC_VK_RESULT(VK_ERROR_FRAGMENTED_POOL)
    TRAFFICLOC_VK_RESULT(VK_ERROR_UNKNOWN)
    TRAFFICLOC_VK_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
    TRAFFICLOC_VK_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    TRAFFICLOC_VK_RESULT(VK_ERROR_FRAGMENTATION)
    TRAFFICLOC_VK_RESULT(VK_PIPELINE_COMPILE_REQUIRED)
#undef TRAFFICLOC_VK_RESULT
    default:
      return "VK_RESULT_UNKNOWN";
  }
}

void check(VkResult result, const char* call) {
  if (result >= 0) return;
  std::string msg = std::string(call) + " failed: " + result_name(result);
  if (result == VK_ERROR_OUT_OF_DEVICE_MEMORY || result == VK_ERROR_OUT_OF_HOST_MEMORY)
    msg += " (the device ran out of memory: try smaller inputs or another device)";
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER)
    msg += " (no Vulkan 1.2 driver: install mesa-vulkan-drivers for the lavapipe CPU device)";
  throw VulkanError(msg);
}

}  // namespace trafficloc::vk
