#include "vk/instance.hpp"

#include <cstring>
#include <string>

#include "trafficloc/vk/error.hpp"

namespace trafficloc::vk {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool has_layer(const char* name) {
  uint32_t n = 0;
  api().vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  api().vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

VkDebugUtilsMessengerCreateInfoEXT messenger_info() {
  VkDebugUtilsMessengerCreateInfoEXT info{};
  info.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
  info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT;
  info.pfnUserCallback = debug_messenger_callback;
  return info;
}

}  // namespace

Instance::Instance(bool validation) {
  load_global_api();
  uint32_t version = VK_API_VERSION_1_0;
  if (api().vkEnumerateInstanceVersion) api().vkEnumerateInstanceVersion(&version);
  if (version < VK_API_VERSION_1_2)
    throw VulkanError("the Vulkan loader supports only Vulkan " +
                      std::to_string(VK_API_VERSION_MAJOR(version)) + "." +
                      std::to_string(VK_API_VERSION_MINOR(version)) + "; trafficloc needs 1.2");

  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "trafficloc";
  app.pEngineName = "trafficloc";
  app.apiVersion = VK_API_VERSION_1_2;

  std::vector<const char*> layers, extensions;
  if (validation) {
    if (!has_layer(kValidationLayer))
      throw VulkanError(std::string("validation was requested but ") + kValidationLayer +
                        " is not installed (Debian: vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkDebugUtilsMessengerCreateInfoEXT dbg = messenger_info();
  VkInstanceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  if (validation) info.pNext = &dbg;  // also reports problems inside vkCreateInstance itself
  TL_VK(api().vkCreateInstance(&info, nullptr, &instance_), "vkCreateInstance");
  load_instance_api(instance_);
  if (validation) {
    if (!api().vkCreateDebugUtilsMessengerEXT)
      throw VulkanError("VK_EXT_debug_utils is unavailable: cannot report validation messages");
    TL_VK(api().vkCreateDebugUtilsMessengerEXT(instance_, &dbg, nullptr, &messenger_),
          "vkCreateDebugUtilsMessengerEXT");
  }
}

Instance::~Instance() {
  if (messenger_) api().vkDestroyDebugUtilsMessengerEXT(instance_, messenger_, nullptr);
  if (instance_) api().vkDestroyInstance(instance_, nullptr);
}

std::vector<VkPhysicalDevice> Instance::physical_devices() const {
  uint32_t n = 0;
  TL_VK(api().vkEnumeratePhysicalDevices(instance_, &n, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> devices(n);
  TL_VK(api().vkEnumeratePhysicalDevices(instance_, &n, devices.data()), "vkEnumeratePhysicalDevices");
  devices.resize(n);
  return devices;
}

}  // namespace trafficloc::vk
