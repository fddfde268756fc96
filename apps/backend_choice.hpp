#pragma once
// --backend cpu|vulkan, --device, --device-profile and --precision for the commands that run the
// network.
#include <memory>
#include <string>

#include "args.hpp"
#include "trafficloc/core/backend.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/vk/context.hpp"

namespace trafficloc::cli {

// --device: a Vulkan device index or name substring (empty: TRAFFICLOC_DEVICE or the best one).
OptionSpec device_option();
// --device-profile: caps the device's limits to a built-in profile (vk/device_profile.hpp);
// empty: TRAFFICLOC_DEVICE_PROFILE, "none": the device's own limits.
OptionSpec device_profile_option();
// The Vulkan context options those two give.
vk::ContextOptions vulkan_options(const ArgParser& parser);
// --precision auto|fp32|fp16: the network's storage for inference (model::Precision).
OptionSpec precision_option();
model::Precision precision_of(const ArgParser& parser);

// backend: "cpu" (Eigen; threads 0 = all cores) or "vulkan" (on the device `vulkan` chooses).
// Throws UsageError for other names.
std::unique_ptr<Backend> make_backend(const std::string& backend, const vk::ContextOptions& vulkan, int threads);

}  // namespace trafficloc::cli
