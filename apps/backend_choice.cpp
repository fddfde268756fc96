#include "backend_choice.hpp"

#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/vk/device_profile.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::cli {

OptionSpec device_option() {
  return {"device", "Vulkan device index or name substring (default: TRAFFICLOC_DEVICE or the best one)", true, ""};
}

OptionSpec device_profile_option() {
  std::vector<std::string> names;
  for (const vk::DeviceProfile& p : vk::device_profiles()) names.push_back(p.name);
  names.push_back("none");
  return choice_option("device-profile",
                       "cap the Vulkan device's limits to those of a weaker device (default: "
                       "TRAFFICLOC_DEVICE_PROFILE; see `trafficloc devices --profiles`)",
                       "", names);
}

vk::ContextOptions vulkan_options(const ArgParser& parser) {
  vk::ContextOptions o;
  o.device = parser.get("device");
  o.device_profile = parser.get("device-profile");
  return o;
}

OptionSpec precision_option() {
  return choice_option("precision",
                       "storage of the network's weights and activations: fp16 (Vulkan devices with 16-bit "
                       "storage buffers; fp32 arithmetic), fp32, or auto (fp16 on GPUs with 16-bit storage buffers, "
                       "fp32 on CPU devices such as lavapipe)",
                       "auto", {"auto", "fp32", "fp16"});
}

model::Precision precision_of(const ArgParser& parser) { return model::precision_from_string(parser.get("precision")); }

std::unique_ptr<Backend> make_backend(const std::string& backend, const vk::ContextOptions& vulkan, int threads) {
  if (backend == "cpu") return std::make_unique<cpu::CpuBackend>(threads);
  if (backend != "vulkan") throw UsageError("--backend expects cpu or vulkan, got '" + backend + "'");
  return std::make_unique<vk::VulkanBackend>(vulkan);
}

}  // namespace trafficloc::cli
