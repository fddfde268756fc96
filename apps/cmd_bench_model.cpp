// `trafficloc bench model`: the network's forward per image-tile pair by stage, a training
// step, GFLOP per forward next to the GEMM rate of the same run, on each preset and backend.
#include <Eigen/Geometry>
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "args.hpp"
#include "backend_choice.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "process_memory.hpp"
#include "trafficloc/core/gemm.hpp"
#include "trafficloc/geometry/tiling.hpp"
#include "trafficloc/model/trafficloc_net.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/train_step.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::cli {
namespace {

using namespace tensor;

// A synthetic scene: ground, walls and poles in a 50 m tile, a camera 7 m up looking into it.
struct BenchScene {
  PointCloud map;
  Tile tile;
  RgbImage image;
  Intrinsics K;
  Pose T_cam_world;
};

BenchScene bench_scene(const model::ModelConfig& c) {
  BenchScene s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 50.f), h(0.f, 8.f);
  for (int i = 0; i < 60000; ++i) {
    const float x = u(rng), y = u(rng);
    const int kind = i % 4;
    if (kind < 2) s.map.xyz.push_back({x, y, 0.f});
    else if (kind == 2) s.map.xyz.push_back({std::floor(x / 10.f) * 10.f, y, h(rng)});
    else s.map.xyz.push_back({x, std::floor(y / 12.f) * 12.f, h(rng)});
  }
  s.tile = make_tiles(s.map).front();
  s.image = RgbImage(c.image_width, c.image_height);
  for (auto& v : s.image.rgb) v = std::uint8_t(rng() & 255);
  s.K = Intrinsics::from_hfov(c.image_width, c.image_height, M_PI / 2);
  // Camera at (5, 5, 7) looking along +x+y, pitched down 25 degrees.
  const Eigen::Vector3d centre(5, 5, 7), fwd = Eigen::Vector3d(std::cos(0.44), std::cos(0.44), -std::sin(0.44) * 1.41).normalized();
  const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized(), down = fwd.cross(right);
  s.T_cam_world.R.row(0) = right.transpose();
  s.T_cam_world.R.row(1) = down.transpose();
  s.T_cam_world.R.row(2) = fwd.transpose();
  s.T_cam_world.t = -s.T_cam_world.R * centre;
  return s;
}

struct Timing {
  double image_ms = 0, tile_ms = 0, fine_ms = 0, train_ms = 0;
  double image_gflop = 0, tile_gflop = 0, fine_gflop = 0;  // counted in the last run
  double forward_ms() const { return image_ms + tile_ms + fine_ms; }
  double forward_gflop() const { return image_gflop + tile_gflop + fine_gflop; }
};

// The network and one training sample of the bench scene on a backend.
struct BenchNet {
  model::TrafficLocNet net;
  train::TrainingSample sample;
  BenchNet(Backend& be, const model::ModelConfig& c) : net(nn::Scope::root(be, 1), c) {
    const BenchScene sc = bench_scene(c);
    train::SampleOptions so;
    so.augment = false;
    sample = train::make_training_sample(c, sc.image, nullptr, sc.K, sc.T_cam_world, sc.map, sc.tile, so, 3);
  }
};

// The three forward stages, timed and counted; `between` runs after each stage (profiling).
struct StageFigures {
  double ms[3] = {0, 0, 0}, gflop[3] = {0, 0, 0};
};
template <class Between>
StageFigures forward_stages(Backend& be, const BenchNet& b, const model::ModelConfig& c, Between between) {
  NoGradGuard ng;
  StageFigures f;
  double t0 = now_ms();
  FlopCount image_flops;
  const model::EncodedImage e = b.net.encode_image(model::image_tensor(be, b.sample.image, b.net.storage()));
  be.finish();
  f.ms[0] = now_ms() - t0, f.gflop[0] = image_flops.gflop();
  between(0);
  t0 = now_ms();
  FlopCount tile_flops;
  const model::TileOutput o = b.net.match_tile(e, b.sample.tile, false);
  o.similarity.to_host();
  f.ms[1] = now_ms() - t0, f.gflop[1] = tile_flops.gflop();
  between(1);
  t0 = now_ms();
  FlopCount fine_flops;
  const int64_t m = o.similarity.dim(0);
  std::vector<int32_t> rows(static_cast<std::size_t>(m));
  std::vector<Eigen::Vector2i> tl(static_cast<std::size_t>(m), Eigen::Vector2i(0, 0));
  for (int64_t i = 0; i < m; ++i) rows[std::size_t(i)] = int32_t(i);
  const Tensor uv = window_soft_argmax(reshape(o.similarity, {m, c.grid_rows(), c.grid_cols()}), 2, c.coarse_temperature);
  soft_argmax(b.net.fine_logits(e, o, rows, tl), 1.f).to_host();
  uv.to_host();
  f.ms[2] = now_ms() - t0, f.gflop[2] = fine_flops.gflop();
  between(2);
  return f;
}

Timing time_model(Backend& be, const model::ModelConfig& c, int runs) {
  BenchNet b(be, c);
  nn::Adam adam(b.net.parameters(), {});
  std::vector<double> img, tile, fine, step;
  StageFigures f;
  Arena arena(be);
  for (int r = 0; r < runs + 1; ++r) {  // the first run warms up (kernels, arena)
    f = forward_stages(be, b, c, [](int) {});
    if (r > 0) img.push_back(f.ms[0]), tile.push_back(f.ms[1]), fine.push_back(f.ms[2]);
    std::mt19937_64 rng(r);
    double t0 = now_ms();
    adam.zero_grad();
    train::train_step(b.net, b.sample, {}, rng);
    adam.step();
    be.finish();
    if (r > 0) step.push_back(now_ms() - t0);
  }
  return {median(img), median(tile), median(fine), median(step), f.gflop[0], f.gflop[1], f.gflop[2]};
}

// --profile: one forward on a profiling Vulkan context (a warm-up first), the per-kernel table
// of each stage. Timestamps around every dispatch slow it down, so it is not the timed run.
void profile_vulkan_forward(vk::ContextOptions vo, const model::ModelConfig& c, const std::string& preset) {
  vo.profiling = true;
  vk::VulkanBackend gpu(vo);
  if (!gpu.context().profiling()) {
    std::cout << "\n" << gpu.name() << " has no timestamps: no kernel profile\n";
    return;
  }
  BenchNet b(gpu, c);
  Arena arena(gpu);
  forward_stages(gpu, b, c, [](int) {});
  gpu.context().profiler().reset();
  const char* stage_names[3] = {"image encoder", "tile (points + fusion + heads)", "fine"};
  forward_stages(gpu, b, c, [&](int stage) {
    gpu.finish();
    std::cout << format("\n%s, vulkan kernels of the %s (%.1f ms on the device):\n", preset.c_str(),
                        stage_names[stage], gpu.context().profiler().total_us() / 1000.0)
              << gpu.context().profiler().format_table();
    gpu.context().profiler().reset();
  });
}

double gemm_gflops(Backend& be) {
  const int n = 512;
  Tensor a = Tensor::full(be, {n, n}, 0.5), b = Tensor::full(be, {n, n}, 0.25);
  NoGradGuard ng;
  matmul(a, b).to_host();
  std::vector<double> t;
  for (int r = 0; r < 5; ++r) {
    const double t0 = now_ms();
    matmul(a, b).to_host();
    t.push_back(now_ms() - t0);
  }
  return 2.0 * n * n * n / (median(t) * 1e6);
}

// One preset on one backend: its timings, the GEMM rate of the same backend and the memory.
struct Row {
  std::string preset, backend, device;
  Timing t;
  double gemm_gflops = 0, peak_rss_mb = 0, vulkan_mb = -1;
  bool rss_reset = false;
};

// The targets for the edge preset on the 2-core machine.
constexpr double kTargetForwardMs = 300, kTargetRatio = 6, kTargetSamplesPerS = 4;

nlohmann::json row_json(const Row& r) {
  const Timing& t = r.t;
  return {{"preset", r.preset}, {"backend", r.backend}, {"device", r.device},
          {"image_encoder_ms", t.image_ms}, {"tile_ms", t.tile_ms}, {"fine_ms", t.fine_ms},
          {"forward_ms", t.forward_ms()}, {"train_step_ms", t.train_ms}, {"samples_per_s", 1000.0 / t.train_ms},
          {"gflop", {{"image_encoder", t.image_gflop}, {"tile", t.tile_gflop}, {"fine", t.fine_gflop},
                     {"forward", t.forward_gflop()}}},
          {"forward_gflops", t.forward_gflop() / (t.forward_ms() * 1e-3)}, {"gemm_gflops", r.gemm_gflops},
          {"peak_rss_mb", r.peak_rss_mb}, {"peak_rss_per_backend", r.rss_reset},
          {"vulkan_device_memory_mb", r.vulkan_mb < 0 ? nlohmann::json() : nlohmann::json(r.vulkan_mb)}};
}

void print_table(const std::vector<Row>& rows) {
  std::cout << "| preset | backend | image encoder ms | tile (points + fusion + heads) ms | fine ms | forward ms "
               "| GFLOP per forward | forward GFLOP/s | GEMM 512^3 GFLOP/s | train step ms | samples/s "
               "| peak RSS MiB | Vulkan memory MiB |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const Timing& t = r.t;
    std::cout << format("| %s | %s | %.1f | %.1f | %.1f | %.1f | %.2f | %.1f | %.1f | %.1f | %.2f | %.0f%s | %s |\n",
                        r.preset.c_str(), r.backend.c_str(), t.image_ms, t.tile_ms, t.fine_ms, t.forward_ms(),
                        t.forward_gflop(), t.forward_gflop() / (t.forward_ms() * 1e-3), r.gemm_gflops, t.train_ms,
                        1000.0 / t.train_ms, r.peak_rss_mb, r.rss_reset ? "" : " (process)",
                        r.vulkan_mb < 0 ? "-" : format("%.0f", r.vulkan_mb).c_str());
  }
  std::cout << "\n";
  for (const Row& r : rows) std::cout << r.backend << ": " << r.device << "\n";
}

// Vulkan / CPU per stage for each preset timed on both, and the edge preset's targets.
nlohmann::json ratios(const std::vector<Row>& rows, bool print) {
  nlohmann::json out = nlohmann::json::array();
  for (const Row& cpu_row : rows) {
    if (cpu_row.backend != "cpu") continue;
    const Timing& c = cpu_row.t;
    if (print && cpu_row.preset == "edge")
      std::cout << format("\ntarget: edge forward on the CPU backend %.1f ms (%s, < %.0f ms); training %.2f samples/s (%s, >= %.0f)\n",
                          c.forward_ms(), c.forward_ms() < kTargetForwardMs ? "met" : "missed", kTargetForwardMs,
                          1000.0 / c.train_ms, 1000.0 / c.train_ms >= kTargetSamplesPerS ? "met" : "missed",
                          kTargetSamplesPerS);
    for (const Row& vk_row : rows) {
      if (vk_row.backend != "vulkan" || vk_row.preset != cpu_row.preset) continue;
      const Timing& v = vk_row.t;
      const double fwd = v.forward_ms() / c.forward_ms();
      out.push_back({{"preset", cpu_row.preset}, {"image_encoder", v.image_ms / c.image_ms},
                     {"tile", v.tile_ms / c.tile_ms}, {"fine", v.fine_ms / c.fine_ms}, {"forward", fwd},
                     {"train_step", v.train_ms / c.train_ms}, {"forward_target", kTargetRatio},
                     {"forward_met", fwd <= kTargetRatio}});
      if (print)
        std::cout << format("%s, vulkan / cpu: image encoder %.2fx, tile %.2fx, fine %.2fx, forward %.2fx (%s, target <= %.0fx), "
                            "training step %.2fx\n",
                            cpu_row.preset.c_str(), v.image_ms / c.image_ms, v.tile_ms / c.tile_ms, v.fine_ms / c.fine_ms,
                            fwd, fwd <= kTargetRatio ? "met" : "missed", kTargetRatio, v.train_ms / c.train_ms);
    }
  }
  return out;
}

int run_bench_model(const Args& args) {
  ArgParser p(
      "trafficloc bench model [--presets edge,paper] [--backends cpu,vulkan] [--runs N] [--json]\n"
      "Times the network per image-tile pair by stage (image encoder once per image, the tile's point\n"
      "encoder + fusion + heads, fine matching of every group) and one training step; counts the\n"
      "GFLOP of each stage (GEMMs, convolutions, attention) and reports the peak memory, and the\n"
      "Vulkan / CPU ratios when both backends run.",
      {{"presets", "comma-separated model presets", true, "edge"},
       {"backends", "comma-separated backends (cpu, vulkan)", true, "cpu,vulkan"},
       device_option(),
       device_profile_option(),
       threads_option(),
       integer_option("runs", "timed runs (median reported)", "3", 1),
       flag_option("json", "print JSON instead of a table"),
       flag_option("profile", "also print the Vulkan kernels of each stage (one profiled forward)")});
  if (!p.parse(args)) return 0;
  if (p.has("json") && p.has("profile")) throw UsageError("--profile prints kernel tables and does not combine with --json");
  const int runs = p.get_int("runs");
  const auto backends = choice_list_value(p.get("backends"), "backends", {"cpu", "vulkan"});
  const auto presets = choice_list_value(p.get("presets"), "presets", {"edge", "paper"});
  std::vector<Row> rows;
  for (const std::string& backend_name : backends) {
    auto be = make_backend(backend_name, vulkan_options(p), p.get_int("threads"));
    const double gf = gemm_gflops(*be);
    for (const std::string& preset : presets) {
      Row r;
      r.preset = preset;
      r.backend = backend_name;
      r.device = be->name();
      r.gemm_gflops = gf;
      r.rss_reset = reset_peak_rss();
      r.t = time_model(*be, model::model_preset(preset), runs);
      r.peak_rss_mb = peak_rss_mb();
      r.vulkan_mb = vulkan_reserved_mb(*be);
      rows.push_back(r);
    }
  }
  if (p.has("json")) {
    nlohmann::json out;
    out["rows"] = nlohmann::json::array();
    for (const Row& r : rows) out["rows"].push_back(row_json(r));
    out["vulkan_over_cpu"] = ratios(rows, false);
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  print_table(rows);
  ratios(rows, true);
  if (p.has("profile") && std::find(backends.begin(), backends.end(), "vulkan") != backends.end())
    for (const std::string& preset : presets)
      profile_vulkan_forward(vulkan_options(p), model::model_preset(preset), preset);
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(bench_model, "bench model", "the network's forward by stage and a training step, per preset and backend", run_bench_model);

}  // namespace trafficloc::cli
