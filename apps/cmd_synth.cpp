// `trafficloc synth`: generate a synthetic intersection dataset; `trafficloc synth preview`:
// pictures to check one at a glance.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "args.hpp"
#include "command.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/sim/dataset_generator.hpp"
#include "trafficloc/sim/preview.hpp"
#include "trafficloc/sim/world_style.hpp"

namespace trafficloc::cli {
namespace {

namespace fs = std::filesystem;

std::string duration_text(double s) {
  char buf[32];
  const long t = long(s + 0.5);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

void parse_resolution(const std::string& text, int& w, int& h) {
  if (std::sscanf(text.c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0 || w > 8192 || h > 8192)
    throw UsageError("--resolution expects WIDTHxHEIGHT, e.g. 512x288 or 1920x1080, got '" + text + "'");
}

int run_synth(const Args& args) {
  ArgParser p(
      "trafficloc synth --out DIR [--preset small|paper] [options]\n"
      "Generates synthetic intersections following the Carla Intersection capture protocol: a LiDAR map per\n"
      "intersection, camera images with depth and poses, tiles with their associated images\n"
      "(format: docs/dataset_format.md). Same seed and settings give byte-identical files.",
      {{"out", "dataset folder to write", true, ""},
       {"preset", "paper (75 intersections, 55,776 images) or small (3 intersections)", true, "small"},
       {"seed", "global seed", true, "1"},
       {"resolution", "image size WIDTHxHEIGHT (the paper: 1920x1080)", true, "512x288"},
       {"threads", "worker threads", true, "2"},
       {"no-depth", "do not write depth images", false, ""},
       {"overwrite", "replace an existing dataset folder", false, ""},
       {"resume", "continue an interrupted run, keeping finished intersections", false, ""},
       {"max-intersections", "stop after generating this many intersections (resume later)", true, "-1"},
       {"only", "comma-separated intersection names: generate only these (the rest can follow with --resume)", true, ""},
       {"quiet", "no progress lines", false, ""}});
  if (!p.parse(args)) return 0;
  if (!p.positional().empty()) throw UsageError("unexpected argument '" + p.positional()[0] + "'");
  const std::string out = p.get("out");
  if (out.empty()) throw UsageError("--out DIR is required");
  long long seed = -1;
  try {
    std::size_t used = 0;
    seed = std::stoll(p.get("seed"), &used);
    if (used != p.get("seed").size()) seed = -1;
  } catch (const std::exception&) {
    seed = -1;
  }
  if (seed < 0) throw UsageError("--seed expects a non-negative integer, got '" + p.get("seed") + "'");
  sim::GeneratorSettings settings = sim::preset_settings(p.get("preset"), static_cast<std::uint64_t>(seed));
  parse_resolution(p.get("resolution"), settings.width, settings.height);
  settings.threads = p.get_int("threads");
  if (settings.threads < 1 || settings.threads > 256) throw UsageError("--threads must be in 1..256");
  settings.depth = !p.has("no-depth");
  sim::GenerateOptions options;
  options.overwrite = p.has("overwrite");
  options.resume = p.has("resume");
  if (options.overwrite && options.resume) throw UsageError("--overwrite and --resume exclude each other");
  options.max_intersections = p.get_int("max-intersections");
  if (p.has("only")) {
    std::string list = p.get("only"), item;
    for (std::size_t i = 0; i <= list.size(); ++i) {
      if (i == list.size() || list[i] == ',') {
        if (!item.empty()) options.only.push_back(item);
        item.clear();
      } else {
        item += list[i];
      }
    }
    if (options.only.empty()) throw UsageError("--only expects intersection names, e.g. city_01,downtown_01");
  }
  const bool quiet = p.has("quiet");
  auto last = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  options.progress = [&](const sim::GenerationProgress& g) {
    const auto now = std::chrono::steady_clock::now();
    if (quiet || (now - last < std::chrono::seconds(2) && g.images_done != g.images_total)) return;
    last = now;
    std::fprintf(stderr, "\r[%d/%d] %-16s images %zu/%zu  %.1f img/s  elapsed %s  left %s   ", g.intersections_done,
                 g.intersections_total, g.current.c_str(), g.images_done, g.images_total, g.images_per_s,
                 duration_text(g.elapsed_s).c_str(), duration_text(g.eta_s).c_str());
    std::fflush(stderr);
  };
  std::cerr << "synth: preset " << settings.preset << ", " << settings.intersections.size() << " intersections, "
            << sim::total_images(settings) << " images at " << settings.width << "x" << settings.height << " -> "
            << out << "\n";
  const auto r = sim::generate_dataset(out, settings, options);
  if (!quiet) std::fprintf(stderr, "\n");
  std::printf("generated %d intersections (%d already done), %zu images in %.1f s\n", r.generated, r.skipped,
              r.images, r.seconds);
  if (r.generated > 0) {
    std::printf("  rendering: %.2f images/s (%.1f s)\n", r.images / std::max(r.render_seconds, 1e-9), r.render_seconds);
    std::printf("  LiDAR: %.2f M rays/s (%zu rays, %.1f s incl. voxel grid), %zu map points in total\n",
                r.lidar_rays / std::max(r.lidar_seconds, 1e-9) / 1e6, r.lidar_rays, r.lidar_seconds, r.map_points);
  }
  std::printf("  dataset size: %.1f MB\n", r.bytes / 1e6);
  return 0;
}

int run_synth_preview(const Args& args) {
  ArgParser p("trafficloc synth preview DATASET [--out DIR] [--images N] [--only NAME]\n"
              "Writes one picture per intersection: camera images with the map projected (coloured by depth)\n"
              "and a top view of the map with the camera positions.",
              {{"out", "folder for the pictures (default: DATASET/preview)", true, ""},
               {"images", "camera images per picture", true, "4"},
               {"panel-width", "width of each camera image in the picture (pixels)", true, "512"},
               {"top-size", "size of the top view (pixels)", true, "576"},
               {"only", "only this intersection", true, ""}});
  if (!p.parse(args)) return 0;
  if (p.positional().size() != 1) throw UsageError("expected one DATASET folder");
  const io::Dataset dataset(p.positional()[0]);
  const std::string out = p.has("out") ? p.get("out") : (fs::path(dataset.root()) / "preview").string();
  fs::create_directories(out);
  sim::PreviewOptions options;
  const int n = p.get_int("images");
  if (n < 1 || n > 16) throw UsageError("--images must be in 1..16");
  options.images = std::size_t(n);
  options.panel_width = p.get_int("panel-width");
  options.top_view_size = p.get_int("top-size");
  if (options.panel_width < 64 || options.panel_width > 4096 || options.top_view_size < 64 || options.top_view_size > 4096)
    throw UsageError("--panel-width and --top-size must be in 64..4096");
  int written = 0, pending = 0;
  for (const auto& e : dataset.index().intersections) {
    if (p.has("only") && e.name != p.get("only")) continue;
    if (!fs::exists(fs::path(dataset.folder(e.name)) / "intersection.json")) {
      ++pending;
      continue;
    }
    const auto rec = dataset.intersection(e.name);
    const std::string path = (fs::path(out) / (e.name + ".png")).string();
    write_png(path, sim::preview_intersection(dataset, rec, options));
    std::cout << path << "\n";
    ++written;
  }
  if (pending > 0) std::cerr << "preview: " << pending << " intersections not generated yet, skipped\n";
  TL_CHECK(written > 0, "no intersection to preview" << (p.has("only") ? " named " + p.get("only") : std::string()));
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(synth, "synth", "generate synthetic intersections (LiDAR map, images, poses, tiles)", run_synth);
TRAFFICLOC_COMMAND(synth_preview, "synth preview", "pictures to check a synthetic dataset at a glance",
                   run_synth_preview);

}  // namespace trafficloc::cli
