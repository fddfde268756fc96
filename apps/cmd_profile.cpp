// `trafficloc profile`: one localization on the Vulkan device with a timestamp around every
// dispatch: the per-kernel table, the per-stage breakdown and optionally a Chrome trace; the
// CPU backend's stage times from the same run beside it.
#include <cmath>
#include <cstdio>

#include "args.hpp"
#include "backend_choice.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/geometry/point_cloud_io.hpp"
#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::cli {
namespace {

int run_profile(const Args& args) {
  ArgParser p(
      "trafficloc profile --map MAP.pcd --image CAM.png [--hfov DEG] [--model FILE] [--trace trace.json]\n"
      "Runs one localization twice on the Vulkan device (the first run compiles the kernels) and profiles the\n"
      "second: time per kernel (calls, total, mean, share) and per stage; the CPU backend's stages beside it.",
      {{"map", "point cloud map", true, ""},
       {"image", "camera image", true, ""},
       number_option("hfov", "horizontal field of view in degrees", "90", 1, 179),
       {"model", "model file (default: the shipped model)", true, ""},
       device_option(),
       device_profile_option(),
       precision_option(),
       threads_option(),
       {"trace", "write a Chrome trace (Perfetto, chrome://tracing) of the profiled run", true, ""},
       flag_option("no-cpu", "skip the CPU backend comparison")});
  if (!p.parse(args)) return 0;
  if (p.get("map").empty() || p.get("image").empty()) throw UsageError("--map and --image are required");
  const double hfov = p.get_double("hfov");
  const int threads = p.get_int("threads");
  check_output_file(p.get("trace"), "trace", true);
  const RgbImage image = read_png(p.get("image"));
  const Intrinsics K = Intrinsics::from_hfov(image.width, image.height, hfov * M_PI / 180);
  const PointCloud map = read_point_cloud(p.get("map"));
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");

  vk::ContextOptions vo;
  vo = vulkan_options(p);
  vo.profiling = true;
  vk::VulkanBackend gpu(vo);
  const auto net = model::load_model(gpu, model_path, precision_of(p));
  const localize::PreparedMap prepared = localize::prepare_map(net->config, map);
  localize::localize(*net, image, K, prepared);  // warm-up: pipelines and (lavapipe) JIT
  gpu.context().profiler().reset();
  const localize::Localization r = localize::localize(*net, image, K, prepared);
  std::printf("device: %s\nmodel: %s, %zu tiles\n\n%s\n", gpu.name().c_str(), model_path.c_str(), prepared.tiles.size(),
              gpu.context().profiler().format_table().c_str());
  std::printf("| stage | vulkan ms |%s\n|---|---|%s\n", p.has("no-cpu") ? "" : " cpu ms |", p.has("no-cpu") ? "" : "---|");
  localize::StageTimes cpu_times;
  if (!p.has("no-cpu")) {
    cpu::CpuBackend cpu(threads);
    const auto cpu_net = model::load_model(cpu, model_path);
    localize::localize(*cpu_net, image, K, prepared);
    cpu_times = localize::localize(*cpu_net, image, K, prepared).times;
  }
  auto row = [&](const char* name, double v, double c) {
    if (p.has("no-cpu")) std::printf("| %s | %.1f |\n", name, v);
    else std::printf("| %s | %.1f | %.1f |\n", name, v, c);
  };
  row("image encoder", r.times.image_encoder_ms, cpu_times.image_encoder_ms);
  row("tiles (point encoder, fusion, heads, matching)", r.times.tiles_ms, cpu_times.tiles_ms);
  row("pose (PnP-RANSAC, host)", r.times.pose_ms, cpu_times.pose_ms);
  row("total", r.times.total_ms, cpu_times.total_ms);
  std::printf("\nkernel time on the device: %.1f ms of %.1f ms wall\n", gpu.context().profiler().total_us() / 1000.0,
              r.times.total_ms);
  if (!p.get("trace").empty()) {
    StagedOutputs outputs;
    gpu.context().profiler().write_chrome_trace(outputs.staged(p.get("trace")));
    outputs.commit();
  }
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(profile, "profile", "one localization with a timestamp per Vulkan dispatch: kernels and stages", run_profile);

}  // namespace trafficloc::cli
