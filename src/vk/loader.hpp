#pragma once
// Loads the Vulkan loader (libvulkan.so.1) at run time, so that a machine without Vulkan still
// runs the CPU backend and gets a clear message instead of failing to start.
#define VK_NO_PROTOTYPES
#include <vulkan/vulkan.h>

namespace trafficloc::vk {

#define TRAFFICLOC_VK_GLOBAL_FUNCTIONS(X) \
  X(vkCreateInstance)                     \
  X(vkEnumerateInstanceLayerProperties)   \
  X(vkEnumerateInstanceExtensionProperties)

#define TRAFFICLOC_VK_INSTANCE_FUNCTIONS(X)    \
  X(vkDestroyInstance)                         \
  X(vkEnumeratePhysicalDevices)                \
  X(vkGetPhysicalDeviceProperties)             \
  X(vkGetPhysicalDeviceProperties2)            \
  X(vkGetPhysicalDeviceFeatures2)              \
  X(vkGetPhysicalDeviceMemoryProperties)       \
  X(vkGetPhysicalDeviceQueueFamilyProperties)  \
  X(vkEnumerateDeviceExtensionProperties)      \
  X(vkCreateDevice)                            \
  X(vkDestroyDevice)                           \
  X(vkGetDeviceQueue)                          \
  X(vkAllocateMemory)                          \
  X(vkFreeMemory)                              \
  X(vkMapMemory)                               \
  X(vkUnmapMemory)                             \
  X(vkCreateBuffer)                            \
  X(vkDestroyBuffer)                           \
  X(vkGetBufferMemoryRequirements)             \
  X(vkBindBufferMemory)                        \
  X(vkCreateBufferView)                        \
  X(vkDestroyBufferView)                       \
  X(vkCreateShaderModule)                      \
  X(vkDestroyShaderModule)                     \
  X(vkCreateDescriptorSetLayout)               \
  X(vkDestroyDescriptorSetLayout)              \
  X(vkCreatePipelineLayout)                    \
  X(vkDestroyPipelineLayout)                   \
  X(vkCreateComputePipelines)                  \
  X(vkDestroyPipeline)                         \
  X(vkCreatePipelineCache)                     \
  X(vkDestroyPipelineCache)                    \
  X(vkGetPipelineCacheData)                    \
  X(vkCreateDescriptorPool)                    \
  X(vkDestroyDescriptorPool)                   \
  X(vkResetDescriptorPool)                     \
  X(vkAllocateDescriptorSets)                  \
  X(vkUpdateDescriptorSets)                    \
  X(vkCreateCommandPool)                       \
  X(vkDestroyCommandPool)                      \
  X(vkAllocateCommandBuffers)                  \
  X(vkFreeCommandBuffers)                      \
  X(vkResetCommandBuffer)                      \
  X(vkBeginCommandBuffer)                      \
  X(vkEndCommandBuffer)                        \
  X(vkCmdBindPipeline)                         \
  X(vkCmdBindDescriptorSets)                   \
  X(vkCmdPushConstants)                        \
  X(vkCmdDispatch)                             \
  X(vkCmdPipelineBarrier)                      \
  X(vkCmdCopyBuffer)                           \
  X(vkCmdFillBuffer)                           \
  X(vkCmdWriteTimestamp)                       \
  X(vkCmdResetQueryPool)                       \
  X(vkCreateQueryPool)                         \
  X(vkDestroyQueryPool)                        \
  X(vkGetQueryPoolResults)                     \
  X(vkCreateFence)                             \
  X(vkDestroyFence)                            \
  X(vkWaitForFences)                           \
  X(vkResetFences)                             \
  X(vkGetFenceStatus)                          \
  X(vkQueueSubmit)                             \
  X(vkDeviceWaitIdle)                          \
  X(vkFlushMappedMemoryRanges)                 \
  X(vkInvalidateMappedMemoryRanges)            \
  X(vkCreateDebugUtilsMessengerEXT)            \
  X(vkDestroyDebugUtilsMessengerEXT)

// The function table. Instance and device functions come from vkGetInstanceProcAddr (the
// loader's trampolines serve every instance and device of the process).
struct Api {
#define TRAFFICLOC_VK_DECLARE(name) PFN_##name name = nullptr;
  PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr = nullptr;
  PFN_vkEnumerateInstanceVersion vkEnumerateInstanceVersion = nullptr;
  TRAFFICLOC_VK_GLOBAL_FUNCTIONS(TRAFFICLOC_VK_DECLARE)
  TRAFFICLOC_VK_INSTANCE_FUNCTIONS(TRAFFICLOC_VK_DECLARE)
#undef TRAFFICLOC_VK_DECLARE
};

// Loads the loader and the global functions; throws VulkanError("no Vulkan loader ...").
Api& load_global_api();
// Fills the instance/device functions for `instance` (extension ones may stay null).
void load_instance_api(VkInstance instance);
// The table (after load_global_api).
Api& api();

// Throws VulkanError "<call> failed: VK_ERROR_..." when result is an error.
void check(VkResult result, const char* call);

}  // namespace trafficloc::vk

#define TL_VK(call_expr, name) ::trafficloc::vk::check((call_expr), name)
