// `trafficloc devices`: the Vulkan devices this machine offers and what matters for compute.
#include <cstdio>
#include <iostream>

#include "args.hpp"
#include "backend_choice.hpp"
#include "command.hpp"
#include "trafficloc/vk/device_info.hpp"
#include "trafficloc/vk/device_profile.hpp"

namespace trafficloc::cli {
namespace {

std::string mib(uint64_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f MiB", double(bytes) / (1 << 20));
  return buf;
}

std::string cap(uint64_t value, bool bytes) {
  if (value == 0) return "-";
  return bytes && value >= (1u << 20) ? mib(value) : std::to_string(value);
}

// The built-in profiles and their caps ("-": the device's own value).
void print_profiles() {
  for (const vk::DeviceProfile& p : vk::device_profiles()) {
    std::cout << p.name << ": " << p.description << "\n"
              << "      workgroup       max " << cap(p.max_workgroup_invocations, false) << " invocations, size "
              << cap(p.max_workgroup_size[0], false) << "x" << cap(p.max_workgroup_size[1], false) << "x"
              << cap(p.max_workgroup_size[2], false) << ", count " << cap(p.max_workgroup_count[0], false) << "\n"
              << "      shared memory   " << cap(p.max_shared_memory_bytes, false) << " bytes, push constants "
              << cap(p.max_push_constants_bytes, false) << " bytes\n"
              << "      storage range   " << cap(p.max_storage_buffer_range, true) << ", texel buffer "
              << cap(p.max_texel_buffer_elements, false) << " elements\n"
              << "      per stage       " << cap(p.max_storage_buffers_per_stage, false) << " storage buffers, "
              << cap(p.max_sampled_per_stage, false) << " texel buffers, " << cap(p.max_resources_per_stage, false)
              << " resources\n"
              << "      alignment       storage " << cap(p.min_storage_buffer_offset_alignment, false) << ", texel "
              << cap(p.min_texel_buffer_offset_alignment, false) << "; max allocation "
              << cap(p.max_memory_allocation_size, true) << "\n"
              << "      fp16            shaderFloat16 " << (p.float16 ? "as the device" : "off") << ", 16-bit storage "
              << (p.storage_16bit ? "as the device" : "off") << "\n";
  }
}

int run_devices(const Args& args) {
  ArgParser parser(
      "Usage: trafficloc devices [--device-profile NAME] [--profiles]\n\nLists the Vulkan devices, "
      "their memory, subgroup size, fp16 support and compute limits.\nThe one marked '*' is used by "
      "default (TRAFFICLOC_DEVICE or --device elsewhere chooses another). With a device profile the "
      "limits shown are the capped ones the runtime plans with.",
      {device_profile_option(), flag_option("profiles", "list the device profiles and their caps")});
  if (!parser.parse(args)) return 0;
  if (parser.has("profiles")) {
    print_profiles();
    return 0;
  }
  std::string profile = parser.get("device-profile");
  if (profile.empty()) profile = vk::device_profile_from_env();
  if (!profile.empty() && profile != "none") vk::find_device_profile(profile);  // an unknown name fails first
  auto devices = vk::list_devices();
  if (!profile.empty() && profile != "none")
    for (auto& d : devices) d = vk::apply_profile(d, vk::find_device_profile(profile));
  if (devices.empty()) {
    std::cerr << "trafficloc devices: no Vulkan device found (install mesa-vulkan-drivers for the "
                 "lavapipe CPU device)\n";
    return 1;
  }
  const uint32_t chosen = vk::choose_device(devices, "");
  for (const auto& d : devices) {
    std::cout << (d.index == chosen ? "* " : "  ") << "[" << d.index << "] " << d.name
              << (d.profile.empty() ? "" : "  (limits capped by profile " + d.profile + ")") << "\n";
    std::cout << "      type            " << vk::to_string(d.type) << "\n"
              << "      driver          " << d.driver_name << " (" << d.driver_info << ")\n"
              << "      vulkan          " << d.api_version_string() << "\n"
              << "      memory heaps   ";
    for (const auto& h : d.heaps)
      std::cout << " " << mib(h.size_bytes) << (h.device_local ? " device-local" : "")
                << (h.host_visible ? " host-visible" : "") << ";";
    std::cout << "\n      unified memory  " << (d.unified_memory ? "yes (no staging copies)" : "no (staging copies)")
              << "\n"
              << "      subgroup size   " << d.subgroup_size << "\n"
              << "      fp16            shaderFloat16 " << (d.shader_float16 ? "yes" : "no") << ", 16-bit storage "
              << (d.storage_buffer_16bit ? "yes" : "no") << ", int8 " << (d.shader_int8 ? "yes" : "no") << "\n"
              << "      timestamps      " << (d.timestamps ? "yes" : "no") << " (period " << d.timestamp_period_ns
              << " ns)\n"
              << "      workgroup       max " << d.max_workgroup_invocations << " invocations, size "
              << d.max_workgroup_size[0] << "x" << d.max_workgroup_size[1] << "x" << d.max_workgroup_size[2]
              << ", count " << d.max_workgroup_count[0] << "x" << d.max_workgroup_count[1] << "x"
              << d.max_workgroup_count[2] << "\n"
              << "      shared memory   " << d.max_shared_memory_bytes << " bytes\n"
              << "      push constants  " << d.max_push_constants_bytes << " bytes\n"
              << "      storage range   " << mib(d.max_storage_buffer_range) << ", offset alignment "
              << d.min_storage_buffer_offset_alignment << "\n"
              << "      texel buffer    " << d.max_texel_buffer_elements << " elements, offset alignment "
              << d.min_texel_buffer_offset_alignment << "\n"
              << "      per stage       " << d.max_storage_buffers_per_stage << " storage buffers, "
              << d.max_sampled_per_stage << " texel buffers, " << d.max_resources_per_stage << " resources\n"
              << "      max allocation  " << mib(d.max_memory_allocation_size) << "\n";
  }
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(devices, "devices", "list Vulkan devices and their compute capabilities", run_devices);

}  // namespace trafficloc::cli
