// `trafficloc bench localize`: one image with the edge preset on a 100 m x 100
// m map (9 tiles): the whole localization and its stages (tiling and sampling,
// image encoder, the network per tile, PnP), the peak memory, on the CPU
// backend and on Vulkan with their ratio from the same run. The intersection is
// generated into a temporary folder by the project's generator (the small
// preset's train intersection, one camera) and removed afterwards.
//
// The tile stage is also timed a second way: all tiles through the network in
// one batch (points concatenated, the image tokens repeated per tile) against
// one call per tile, to show whether batching the tiles would pay
// (docs/model.md has the figures).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "args.hpp"
#include "backend_choice.hpp"
#include "bench_scene.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "process_memory.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/model/positional_encoding.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/training_sample.hpp"

namespace trafficloc::cli {
namespace {

namespace fs = std::filesystem;
using namespace tensor;

constexpr double kTargetCpuMs = 1500, kTargetRatio = 6, kTargetMemoryMb = 1024, kTargetDeviceMb = 512;

// All tiles through the point encoder, the fusion and the heads in one batch:
// the tiles' points concatenated (group and neighbour indices offset per tile),
// the image tokens repeated per tile, batched attention and GEMMs. Returns the
// outputs of tile b as rows [b*M, (b+1)*M).
struct BatchedTiles {
  Tensor similarity, frustum_logits, point_fine;
};
BatchedTiles match_tiles_batched(const model::TrafficLocNet& net, const model::EncodedImage& enc,
                                 const std::vector<model::TileInput>& tiles) {
  const model::ModelConfig& c = net.config;
  const int64_t b = int64_t(tiles.size()), m = int64_t(tiles.front().groups.centres.size()), p = c.patches();
  model::TileInput all;
  all.groups.k = tiles.front().groups.k;
  std::vector<int32_t> centre_rows;
  for (const model::TileInput& t : tiles) {
    TL_CHECK(int64_t(t.groups.centres.size()) == m && t.groups.k == all.groups.k,
             "batched tiles: tiles differ in size");
    const auto n0 = std::uint32_t(all.points.size()), m0 = std::uint32_t(all.groups.centres.size());
    all.points.insert(all.points.end(), t.points.begin(), t.points.end());
    all.groups.centres.insert(all.groups.centres.end(), t.groups.centres.begin(), t.groups.centres.end());
    for (std::uint32_t g : t.groups.groups.group_of_point) all.groups.groups.group_of_point.push_back(m0 + g);
    for (std::uint32_t i : t.groups.centre_indices) {
      all.groups.centre_indices.push_back(n0 + i);
      centre_rows.push_back(int32_t(n0 + i));
    }
    for (std::uint32_t j : t.groups.centre_knn) all.groups.centre_knn.push_back(m0 + j);
  }
  const model::PointFeatures pf = net.point_encoder(all);
  const std::vector<float> pe = model::point_positional_encoding(all.groups.centres, c.dim);
  const Tensor points = add(pf.groups, net.host_tensor({b * m, c.dim}, pe));
  std::vector<int32_t> repeat(std::size_t(b * p));
  for (std::size_t i = 0; i < repeat.size(); ++i) repeat[i] = int32_t(int64_t(i) % p);
  const Tensor image = reshape(gather_rows(reshape(enc.tokens, {p, c.dim}), repeat), {b, p, c.dim});
  const model::FusedFeatures fused = net.fusion(image, reshape(points, {b, m, c.dim}), false);
  const Tensor pts = reshape(fused.points, {b * m, c.dim});
  const Tensor img = reshape(fused.image, {b * p, c.dim});
  BatchedTiles out;
  out.frustum_logits = net.frustum_out(gelu(net.frustum_hidden(pts)));
  const Tensor pc = reshape(l2_normalize(net.point_coarse_head(pts), 1), {b, m, c.dim});
  const Tensor ic = reshape(l2_normalize(net.image_coarse_head(img), 1), {b, p, c.dim});
  out.similarity = reshape(matmul(pc, ic, false, true), {b * m, p});
  const Tensor centre_features = gather_rows(pf.points, centre_rows);
  const Tensor both =
      concat_channels({reshape(pts, {b * m, c.dim, 1, 1}), reshape(centre_features, {b * m, c.point_channels, 1, 1})});
  out.point_fine = l2_normalize(net.point_fine_head(reshape(both, {b * m, c.dim + c.point_channels})), 1);
  return out;
}

// The memory of one stage of the first (cold) localization: the peak resident set during it and
// the Vulkan device memory held at its end (blocks are kept, so this is the peak so far).
struct StageMemory {
  std::string stage;
  double peak_rss_mb = 0, device_mb = -1;
};

struct BackendFigures {
  std::string backend, device;
  std::vector<StageMemory> memory;   // backend, model weights, map tiles, image encoder, tiles, pose
  double device_mb_after_runs = -1;  // after every timed run: no growth means arenas are reused
  double prepare_ms = 0, image_ms = 0, tiles_ms = 0, pose_ms = 0, total_ms = 0;
  double tile_net_ms = 0;          // one tile through the network (per-tile calls), median over runs
  double tile_net_batched_ms = 0;  // per tile, all tiles in one batch
  double batched_max_diff = 0;     // largest |batched - per tile| of the similarities
  double peak_rss_mb = 0, vulkan_mb = -1;
  bool rss_reset = false;
  std::string verdict;
  int inliers = 0, matches = 0;
};

BackendFigures run_backend(const std::string& name, model::Precision precision, const ArgParser& p,
                           const std::string& model_path, const BenchScene& sc, int runs) {
  BackendFigures f;
  f.backend = name;
  f.rss_reset = reset_peak_rss();
  std::unique_ptr<Backend> be;
  auto mark = [&](const char* stage) {
    f.memory.push_back({stage, peak_rss_mb(), vulkan_reserved_mb(*be)});
    reset_peak_rss();
  };
  be = make_backend(name, vulkan_options(p), p.get_int("threads"));
  f.device = be->name();
  mark("backend");
  const auto net = model::load_model(*be, model_path, precision);
  if (net->storage() == tensor::DType::F16) f.backend += " fp16";
  be->finish();
  mark("model weights");
  std::vector<double> prep, img, tiles, pose, total;
  for (int r = 0; r <= runs; ++r) {  // run 0 warms up (pipelines, lavapipe's JIT, arenas)
    const double t0 = now_ms();
    const localize::PreparedMap map = localize::prepare_map(net->config, sc.map);
    const double t_prep = now_ms() - t0;
    localize::LocalizeOptions lo;
    if (r == 0) {
      mark("map tiles");
      lo.after_stage = mark;
    }
    const localize::Localization loc = localize::localize(*net, sc.image, sc.K, map, lo);
    if (r == 0) continue;
    prep.push_back(t_prep);
    img.push_back(loc.times.image_encoder_ms);
    tiles.push_back(loc.times.tiles_ms);
    pose.push_back(loc.times.pose_ms);
    total.push_back(loc.times.total_ms);
    f.verdict = loc.verdict;
    f.inliers = int(loc.pose.inlier_count());
    f.matches = int(loc.matches_all.pixels.size());
  }
  f.prepare_ms = median(prep);
  f.image_ms = median(img);
  f.tiles_ms = median(tiles);
  f.pose_ms = median(pose);
  f.total_ms = median(total);
  // The peaks of the localization itself, before the batched probe below allocates more.
  f.peak_rss_mb = 0;
  for (const StageMemory& m : f.memory) f.peak_rss_mb = std::max(f.peak_rss_mb, m.peak_rss_mb);
  f.peak_rss_mb = std::max(f.peak_rss_mb, peak_rss_mb());
  f.vulkan_mb = f.device_mb_after_runs = vulkan_reserved_mb(*be);

  // The tile stage's network alone: one call per tile, then all tiles in one
  // batch.
  NoGradGuard ng;
  const localize::PreparedMap map = localize::prepare_map(net->config, sc.map);
  const model::ImageWindow w = model::network_window(sc.image.width, sc.image.height, net->config);
  const model::EncodedImage enc = net->encode_image(model::image_tensor(
      *be, crop_resize(sc.image, w.x0, w.y0, w.w, w.h, net->config.image_width, net->config.image_height),
      net->storage()));
  be->finish();
  const double n = double(map.inputs.size());
  std::vector<double> net_tile, net_batched;
  for (int r = 0; r <= runs; ++r) {
    std::vector<float> per_tile;
    double t0 = now_ms();
    for (const model::TileInput& in : map.inputs) {
      const model::TileOutput o = net->match_tile(enc, in, false);
      const std::vector<float> s = o.similarity.to_host();
      o.frustum_logits.to_host();
      o.point_fine.to_host();
      per_tile.insert(per_tile.end(), s.begin(), s.end());
    }
    const double t_tiles = now_ms() - t0;
    t0 = now_ms();
    const BatchedTiles bt = match_tiles_batched(*net, enc, map.inputs);
    const std::vector<float> s = bt.similarity.to_host();
    bt.frustum_logits.to_host();
    bt.point_fine.to_host();
    const double t_batched = now_ms() - t0;
    TL_CHECK(s.size() == per_tile.size(), "bench localize: batched and per-tile outputs differ in size");
    for (std::size_t i = 0; i < s.size(); ++i)
      f.batched_max_diff = std::max(f.batched_max_diff, double(std::abs(s[i] - per_tile[i])));
    if (r == 0) continue;
    net_tile.push_back(t_tiles / n);
    net_batched.push_back(t_batched / n);
  }
  f.tile_net_ms = median(net_tile);
  f.tile_net_batched_ms = median(net_batched);
  return f;
}

int run_bench_localize(const Args& args) {
  ArgParser p(
      "trafficloc bench localize [--backend cpu|vulkan|both] [--runs N] "
      "[--model FILE] [--json]\n"
      "Localizes one image on a generated 100 m x 100 m map (9 tiles) with the "
      "edge model: total and per\n"
      "stage time (median of the runs after a warm-up), peak memory, the CPU "
      "backend next to Vulkan and\n"
      "their ratio, against the targets (CPU total < 1.5 s, Vulkan within 6x, "
      "memory < 1 GB). The tile\n"
      "network is also timed with all tiles in one batch against one call per "
      "tile.",
      {choice_option("backend", "cpu, vulkan or both", "both", {"cpu", "vulkan", "both"}),
       device_option(),
       device_profile_option(),
       choice_option(
           "precision",
           "storage of the network on Vulkan: auto (fp16 on GPUs with 16-bit storage, fp32 on CPU devices), fp32, "
           "fp16, or both (Vulkan twice, fp32 then fp16)",
           "auto", {"auto", "fp32", "fp16", "both"}),
       threads_option(),
       {"model", "model file (default: the shipped models/trafficloc_edge.model)", true, ""},
       integer_option("runs", "timed runs after the warm-up (median reported)", "3", 1),
       flag_option("json", "print JSON instead of a table")});
  if (!p.parse(args)) return 0;
  const int runs = p.get_int("runs");
  const bool json = p.has("json");
  std::vector<std::string> backends = {"cpu", "vulkan"};
  if (p.get("backend") != "both") backends = {p.get("backend")};
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");
  {
    cpu::CpuBackend probe(1);  // a bad model file fails before the generation
    model::load_model(probe, model_path);
  }

  const TempFolder tmp("trafficloc_bench_localize");
  if (!json) std::fprintf(stderr, "bench localize: generating the intersection...\n");
  const BenchScene sc = make_bench_scene(tmp.path, p.get_int("threads"));
  std::size_t tiles = 0;
  {
    cpu::CpuBackend probe(1);
    tiles = localize::prepare_map(model::load_model(probe, model_path)->config, sc.map).tiles.size();
  }

  std::vector<BackendFigures> figures;
  const bool both = p.get("precision") == "both";
  for (const std::string& b : backends) {
    if (b == "vulkan" && both) {
      figures.push_back(run_backend(b, model::Precision::fp32, p, model_path, sc, runs));
      figures.push_back(run_backend(b, model::Precision::fp16, p, model_path, sc, runs));
    } else {
      const model::Precision precision = b == "cpu" || both ? model::Precision::automatic : precision_of(p);
      figures.push_back(run_backend(b, precision, p, model_path, sc, runs));
    }
  }
  // The ratios compare the CPU with the first Vulkan run (fp32 with --precision both).
  const BackendFigures* cpu_f = nullptr;
  const BackendFigures* vk_f = nullptr;
  for (const auto& f : figures)
    if (f.backend == "cpu")
      cpu_f = &f;
    else if (!vk_f)
      vk_f = &f;
  const double ratio = cpu_f && vk_f ? vk_f->total_ms / cpu_f->total_ms : 0;
  double peak_mb = 0;
  for (const auto& f : figures) peak_mb = std::max({peak_mb, f.peak_rss_mb, f.vulkan_mb});

  if (json) {
    nlohmann::json out;
    out["model"] = model_path;
    out["scene"] = {{"intersection", sc.intersection},
                    {"map_points", sc.map.size()},
                    {"tiles", tiles},
                    {"image", {sc.image.width, sc.image.height}},
                    {"generation_s", sc.generation_s}};
    out["runs"] = runs;
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& f : figures)
      rows.push_back({{"backend", f.backend},
                      {"device", f.device},
                      {"times_ms",
                       {{"prepare_map", f.prepare_ms},
                        {"image_encoder", f.image_ms},
                        {"tiles", f.tiles_ms},
                        {"tile_network_per_tile", f.tile_net_ms},
                        {"tile_network_batched_per_tile", f.tile_net_batched_ms},
                        {"pose", f.pose_ms},
                        {"total", f.total_ms},
                        {"total_with_prepare_map", f.total_ms + f.prepare_ms}}},
                      {"batched_max_similarity_difference", f.batched_max_diff},
                      {"peak_rss_mb", f.peak_rss_mb},
                      {"peak_rss_per_backend", f.rss_reset},
                      {"vulkan_device_memory_mb", f.vulkan_mb < 0 ? nlohmann::json() : nlohmann::json(f.vulkan_mb)},
                      {"memory_per_stage",
                       [&] {
                         nlohmann::json stages = nlohmann::json::array();
                         for (const StageMemory& m : f.memory)
                           stages.push_back(
                               {{"stage", m.stage},
                                {"peak_rss_mb", m.peak_rss_mb},
                                {"device_mb", m.device_mb < 0 ? nlohmann::json() : nlohmann::json(m.device_mb)}});
                         return stages;
                       }()},
                      {"verdict", f.verdict},
                      {"inliers", f.inliers},
                      {"matches", f.matches}});
    out["backends"] = rows;
    if (cpu_f && vk_f) out["ratio_vulkan_cpu"] = ratio;
    out["targets"] = {{"cpu_total_ms", kTargetCpuMs},
                      {"ratio", kTargetRatio},
                      {"memory_mb", kTargetMemoryMb},
                      {"peak_memory_mb", peak_mb}};
    if (cpu_f) out["targets"]["cpu_total_met"] = cpu_f->total_ms < kTargetCpuMs;
    if (cpu_f && vk_f) out["targets"]["ratio_met"] = ratio <= kTargetRatio;
    out["targets"]["memory_met"] = peak_mb < kTargetMemoryMb;
    if (vk_f) {
      out["targets"]["device_memory_mb"] = kTargetDeviceMb;
      out["targets"]["device_memory_met"] = vk_f->vulkan_mb < kTargetDeviceMb;
    }
    std::cout << out.dump(2) << "\n";
    return 0;
  }

  std::printf(
      "model %s\nscene %s: %zu map points, %zu tiles, one %dx%d image "
      "(generated in %.1f s); median of %d runs\n\n",
      model_path.c_str(), sc.intersection.c_str(), sc.map.size(), tiles, sc.image.width, sc.image.height,
      sc.generation_s, runs);
  std::string head = "| stage (ms) |", rule = "|---|";
  for (const auto& f : figures) head += " " + f.backend + " |", rule += "---:|";
  if (cpu_f && vk_f) head += " vulkan / cpu |", rule += "---:|";
  std::printf("%s\n%s\n", head.c_str(), rule.c_str());
  auto row = [&](const char* name, auto get) {
    std::string s = format("| %s |", name);
    for (const auto& f : figures) s += format(" %.1f |", get(f));
    if (cpu_f && vk_f) s += format(" %.2f |", get(*cpu_f) > 0 ? get(*vk_f) / get(*cpu_f) : 0.0);
    std::printf("%s\n", s.c_str());
  };
  row("tiling and sampling (prepare_map, once per map)", [](const BackendFigures& f) { return f.prepare_ms; });
  row("image encoder", [](const BackendFigures& f) { return f.image_ms; });
  row("tiles: network + coarse/fine matching, all tiles", [](const BackendFigures& f) { return f.tiles_ms; });
  row("tile network (points + fusion + heads), per tile", [](const BackendFigures& f) { return f.tile_net_ms; });
  row("tile network, all tiles in one batch, per tile", [](const BackendFigures& f) { return f.tile_net_batched_ms; });
  row("PnP (per tile and joint, host)", [](const BackendFigures& f) { return f.pose_ms; });
  row("total (localize)", [](const BackendFigures& f) { return f.total_ms; });
  row("total with prepare_map", [](const BackendFigures& f) { return f.total_ms + f.prepare_ms; });
  std::printf("\n");
  for (const auto& f : figures) {
    std::printf("%s: %s; peak RSS %.0f MiB%s", f.backend.c_str(), f.device.c_str(), f.peak_rss_mb,
                f.rss_reset ? "" : " (process peak: VmHWM could not be reset)");
    if (f.vulkan_mb >= 0) std::printf(", Vulkan device memory %.0f MiB", f.vulkan_mb);
    std::printf(
        "; verdict %s, %d of %d matches inliers; batched vs per-tile "
        "similarity max difference %.2g\n",
        f.verdict.c_str(), f.inliers, f.matches, f.batched_max_diff);
  }
  std::printf(
      "\nmemory of the first (cold) localization, per stage: peak resident set during it; Vulkan device\n"
      "memory held at its end (MiB)\n\n| stage |");
  for (const auto& f : figures) std::printf(" %s peak RSS |%s", f.backend.c_str(), f.vulkan_mb >= 0 ? " device |" : "");
  std::printf("\n|---|");
  for (const auto& f : figures) std::printf("---:|%s", f.vulkan_mb >= 0 ? "---:|" : "");
  std::printf("\n");
  for (std::size_t i = 0; i < figures.front().memory.size(); ++i) {
    std::printf("| %s |", figures.front().memory[i].stage.c_str());
    for (const auto& f : figures) {
      std::printf(" %.0f |", f.memory[i].peak_rss_mb);
      if (f.vulkan_mb >= 0) std::printf(" %.0f |", f.memory[i].device_mb);
    }
    std::printf("\n");
  }
  if (vk_f)
    std::printf("\nVulkan device memory after all %d runs: %.0f MiB (%s: the arenas are reused)\n", runs + 1,
                vk_f->device_mb_after_runs,
                vk_f->device_mb_after_runs <= vk_f->memory.back().device_mb ? "no growth" : "it grew");
  std::printf("\ntargets:");
  if (cpu_f)
    std::printf(" CPU total %.0f ms %s 1500 ms (%s);", cpu_f->total_ms,
                cpu_f->total_ms < kTargetCpuMs ? "<" : ">=", cpu_f->total_ms < kTargetCpuMs ? "met" : "missed");
  if (cpu_f && vk_f)
    std::printf(" Vulkan / CPU %.2fx (%s, target <= 6x);", ratio, ratio <= kTargetRatio ? "met" : "missed");
  std::printf(" peak memory %.0f MiB (%s, target < 1 GB)", peak_mb, peak_mb < kTargetMemoryMb ? "met" : "missed");
  if (vk_f)
    std::printf("; Vulkan device memory %.0f MiB (%s, target < 512 MiB)", vk_f->vulkan_mb,
                vk_f->vulkan_mb < kTargetDeviceMb ? "met" : "missed");
  std::printf("\n");
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(bench_localize, "bench localize",
                   "one localization on a 9-tile map by stage, peak memory, "
                   "CPU next to Vulkan",
                   run_bench_localize);

}  // namespace trafficloc::cli
