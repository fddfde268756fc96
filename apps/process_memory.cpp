#include "process_memory.hpp"

#include <malloc.h>

#include <fstream>
#include <string>

#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::cli {

double peak_rss_mb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1;
}

bool reset_peak_rss() {
  malloc_trim(0);  // freed heap pages would otherwise stay resident and count
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  f.close();
  return f.good();
}

double vulkan_reserved_mb(Backend& backend) {
  if (auto* vk_be = dynamic_cast<vk::VulkanBackend*>(&backend))
    return double(vk_be->context().memory_reserved_bytes()) / (1 << 20);
  return -1;
}

}  // namespace trafficloc::cli
