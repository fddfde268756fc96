#include "backend_choice.hpp"

#include "args.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::cli {

std::unique_ptr<Backend> make_backend(const std::string& backend, const std::string& device, int threads) {
  if (backend == "cpu") return std::make_unique<cpu::CpuBackend>(threads);
  if (backend != "vulkan") throw UsageError("--backend expects cpu or vulkan, got '" + backend + "'");
  vk::ContextOptions o;
  o.device = device;
  return std::make_unique<vk::VulkanBackend>(o);
}

}  // namespace trafficloc::cli
