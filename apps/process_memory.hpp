#pragma once
// The process's memory as the benchmarks report it: the peak resident set, and the Vulkan
// device memory a backend holds (lavapipe's device memory is host memory, counted in both).
#include "trafficloc/core/backend.hpp"

namespace trafficloc::cli {

// The peak resident set (VmHWM) in MiB, -1 where /proc does not tell.
double peak_rss_mb();

// Sets the peak back to the current resident set where the kernel allows it (clear_refs 5),
// so that each backend of one run gets its own peak; false where it could not.
bool reset_peak_rss();

// Device memory held in blocks by a Vulkan backend in MiB; -1 for other backends.
double vulkan_reserved_mb(Backend& backend);

}  // namespace trafficloc::cli
