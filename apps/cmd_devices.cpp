// `trafficloc devices`: the Vulkan devices this machine offers and what matters for compute.
#include <cstdio>
#include <iostream>

#include "args.hpp"
#include "command.hpp"
#include "trafficloc/vk/device_info.hpp"

namespace trafficloc::cli {
namespace {

std::string mib(uint64_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f MiB", double(bytes) / (1 << 20));
  return buf;
}

int run_devices(const Args& args) {
  ArgParser parser("Usage: trafficloc devices\n\nLists the Vulkan devices, their memory, subgroup size, "
                   "fp16 support and compute limits.\nThe one marked '*' is used by default "
                   "(TRAFFICLOC_DEVICE or --device elsewhere chooses another).",
                   {});
  if (!parser.parse(args)) return 0;
  const auto devices = vk::list_devices();
  if (devices.empty()) {
    std::cerr << "trafficloc devices: no Vulkan device found (install mesa-vulkan-drivers for the "
                 "lavapipe CPU device)\n";
    return 1;
  }
  const uint32_t chosen = vk::choose_device(devices, "");
  for (const auto& d : devices) {
    std::cout << (d.index == chosen ? "* " : "  ") << "[" << d.index << "] " << d.name << "\n";
    std::cout << "      type            " << vk::to_string(d.type) << "\n"
              << "      driver          " << d.driver_name << " (" << d.driver_info << ")\n"
              << "      vulkan          " << d.api_version_string() << "\n"
              << "      memory heaps   ";
    for (const auto& h : d.heaps)
      std::cout << " " << mib(h.size_bytes) << (h.device_local ? " device-local" : "")
                << (h.host_visible ? " host-visible" : "") << ";";
    std::cout << "\n      unified memory  " << (d.unified_memory ? "yes (no staging copies)" : "no (staging copies)") << "\n"
              << "      subgroup size   " << d.subgroup_size << "\n"
              << "      fp16            shaderFloat16 " << (d.shader_float16 ? "yes" : "no")
              << ", 16-bit storage " << (d.storage_buffer_16bit ? "yes" : "no")
              << ", int8 " << (d.shader_int8 ? "yes" : "no") << "\n"
              << "      timestamps      " << (d.timestamps ? "yes" : "no") << " (period " << d.timestamp_period_ns << " ns)\n"
              << "      workgroup       max " << d.max_workgroup_invocations << " invocations, size "
              << d.max_workgroup_size[0] << "x" << d.max_workgroup_size[1] << "x" << d.max_workgroup_size[2]
              << ", count " << d.max_workgroup_count[0] << "x" << d.max_workgroup_count[1] << "x" << d.max_workgroup_count[2] << "\n"
              << "      shared memory   " << d.max_shared_memory_bytes << " bytes\n"
              << "      push constants  " << d.max_push_constants_bytes << " bytes\n"
              << "      storage range   " << mib(d.max_storage_buffer_range) << ", offset alignment "
              << d.min_storage_buffer_offset_alignment << "\n"
              << "      texel buffer    " << d.max_texel_buffer_elements << " elements, offset alignment "
              << d.min_texel_buffer_offset_alignment << "\n"
              << "      max allocation  " << mib(d.max_memory_allocation_size) << "\n";
  }
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(devices, "devices", "list Vulkan devices and their compute capabilities", run_devices);

}  // namespace trafficloc::cli
