#pragma once
// --backend cpu|vulkan and --device for the commands that run the network.
#include <memory>
#include <string>

#include "trafficloc/core/backend.hpp"

namespace trafficloc::cli {

// backend: "cpu" (Eigen; threads 0 = all cores) or "vulkan" (device: index or name substring,
// empty = TRAFFICLOC_DEVICE or the best one). Throws UsageError for other names.
std::unique_ptr<Backend> make_backend(const std::string& backend, const std::string& device, int threads);

}  // namespace trafficloc::cli
