#include "trafficloc/vk/validation.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <mutex>

#include "vk/instance.hpp"

namespace trafficloc::vk {

namespace {
std::atomic<uint64_t> g_count{0};
std::mutex g_mutex;
std::string g_last;
ValidationHandler g_handler;  // empty: print to stderr
}  // namespace

bool validation_requested_by_env() {
  const char* v = std::getenv("TRAFFICLOC_VALIDATION");
  return v && *v && std::strcmp(v, "0") != 0;
}

uint64_t validation_message_count() { return g_count.load(); }

std::string last_validation_message() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_last;
}

ValidationHandler set_validation_handler(ValidationHandler handler) {
  std::lock_guard<std::mutex> lock(g_mutex);
  std::swap(g_handler, handler);
  return handler;
}

VKAPI_ATTR VkBool32 VKAPI_CALL debug_messenger_callback(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
  if (!(severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)))
    return VK_FALSE;
  std::string msg = data && data->pMessage ? data->pMessage : "(no message)";
  ++g_count;
  ValidationHandler handler;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_last = msg;
    handler = g_handler;
  }
  if (handler)
    handler(msg);
  else
    std::cerr << "vulkan validation: " << msg << "\n";
  return VK_FALSE;  // never abort the call: the caller sees the same behaviour as without layers
}

}  // namespace trafficloc::vk
