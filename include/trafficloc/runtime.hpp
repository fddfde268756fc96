#pragma once
// The edge runtime's one include: a model file, a map (prepared map file or point cloud in
// memory) and a camera image in, the camera pose out, on the CPU or a Vulkan device. Programs
// outside this tree link it as the shared library libtrafficloc
// (find_package(trafficloc) -> trafficloc::runtime, or pkg-config trafficloc). It holds no PCL,
// Embree, generator or training code. docs/edge_runtime.md shows a complete program.
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/image.hpp"
#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/localize/map_file.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/pose/metrics.hpp"
#include "trafficloc/vk/device_profile.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc {

// The library's version, "MAJOR.MINOR.PATCH" (the CMake project version).
const char* runtime_version();

}  // namespace trafficloc
