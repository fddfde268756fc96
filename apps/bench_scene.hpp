#pragma once
// The benchmarks' scene: the small preset's train intersection with one camera (at the
// junction, 7 m up, pitched 20 degrees down), generated into a temporary folder that is removed
// however the command ends (bench localize, bench startup).
#include <filesystem>
#include <string>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/point_cloud.hpp"
#include "trafficloc/io/image.hpp"

namespace trafficloc::cli {

struct BenchScene {
  std::string intersection;
  PointCloud map;
  RgbImage image;
  Intrinsics K;
  double generation_s = 0;
};

BenchScene make_bench_scene(const std::filesystem::path& dir, int threads);

struct TempFolder {
  std::filesystem::path path;
  explicit TempFolder(const std::string& name);  // under the system's temporary folder, not yet there
  ~TempFolder();
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
};

}  // namespace trafficloc::cli
