#pragma once
// Khronos validation layer support. TRAFFICLOC_VALIDATION=1 in the environment (or
// ContextOptions::validation) enables VK_LAYER_KHRONOS_validation with a debug messenger
// that counts warnings and errors and forwards them to a handler.
#include <cstdint>
#include <functional>
#include <string>

namespace trafficloc::vk {

// True when TRAFFICLOC_VALIDATION is set to a non-zero value.
bool validation_requested_by_env();

// Validation warnings and errors reported so far in this process, by every context.
uint64_t validation_message_count();
std::string last_validation_message();

// Called (on the thread that made the offending Vulkan call) for each warning or error.
// Returns the previous handler. The default handler prints to stderr.
using ValidationHandler = std::function<void(const std::string& message)>;
ValidationHandler set_validation_handler(ValidationHandler handler);

}  // namespace trafficloc::vk
