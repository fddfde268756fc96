// `trafficloc synth`: generate a synthetic intersection dataset; `trafficloc synth preview`:
// pictures to check one at a glance.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <map>

#include "args.hpp"
#include "command.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/sim/dataset_generator.hpp"
#include "trafficloc/sim/look.hpp"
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

// A failed run leaves no partial dataset behind: unless a finished intersection is there (a
// dataset generated in part is a valid one, which --resume continues), everything the run
// created is removed: the folder if it did not exist, else the entries it added or, with
// --overwrite, replaced (the ones still as they were stay). The generator itself removes a
// half-written intersection.
using Entries = std::map<std::string, fs::file_time_type>;

Entries folder_entries(const fs::path& root) {
  Entries entries;
  std::error_code ec;
  if (fs::is_directory(root, ec))
    for (const auto& e : fs::directory_iterator(root, ec)) entries[e.path().filename().string()] = fs::last_write_time(e.path(), ec);
  return entries;
}

void remove_partial_dataset(const fs::path& root, const std::optional<fs::path>& created, const Entries& before,
                            bool overwrite) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (fs::exists(e.path() / "intersection.json", ec)) return;
  if (created) {
    fs::remove_all(*created, ec);
    return;
  }
  for (const auto& [name, time] : folder_entries(root)) {
    const auto it = before.find(name);
    if (it == before.end() || (overwrite && it->second != time)) fs::remove_all(root / name, ec);
  }
}

std::vector<std::string> look_names() {
  std::vector<std::string> v;
  for (const sim::Look& l : sim::looks()) v.push_back(l.name);
  return v;
}

std::string look_help() {
  std::string h = "how the scenes are rendered (same geometry, poses and maps):";
  for (const sim::Look& l : sim::looks()) h += " " + l.name + " (" + l.description + ");";
  h.back() = '.';
  return h;
}

int run_synth(const Args& args) {
  ArgParser p(
      "trafficloc synth --out DIR [--preset small|paper] [options]\n"
      "Generates synthetic intersections following the Carla Intersection capture protocol: a LiDAR map per\n"
      "intersection, camera images with depth and poses, tiles with their associated images\n"
      "(format: docs/dataset_format.md). Same seed and settings give byte-identical files.",
      {{"out", "dataset folder to write", true, ""},
       choice_option("preset", "paper (75 intersections, 55,776 images) or small (3 intersections)", "small",
                     {"small", "paper"}),
       integer_option("seed", "global seed", "1", 0, std::numeric_limits<long long>::max()),
       {"resolution", "image size WIDTHxHEIGHT (the paper: 1920x1080)", true, "512x288"},
       integer_option("threads", "worker threads", "2", 1, 256),
       choice_option("look", look_help(), "clear", look_names()),
       flag_option("no-depth", "do not write depth images"),
       flag_option("overwrite", "replace an existing dataset folder"),
       flag_option("resume", "continue an interrupted run, keeping finished intersections"),
       integer_option("max-intersections", "stop after generating this many intersections (resume later; -1: all)",
                      "-1", -1),
       {"only", "comma-separated intersection names: generate only these (the rest can follow with --resume)", true,
        ""},
       flag_option("quiet", "no progress lines")});
  if (!p.parse(args)) return 0;
  const std::string out = p.get("out");
  if (out.empty()) throw UsageError("--out DIR is required");
  sim::GeneratorSettings settings =
      sim::preset_settings(p.get("preset"), static_cast<std::uint64_t>(p.get_integer("seed")));
  const auto size = dims_value(p.get("resolution"), "resolution", 2, 1, 8192, "WIDTHxHEIGHT, e.g. 512x288 or 1920x1080");
  settings.width = int(size[0]);
  settings.height = int(size[1]);
  settings.threads = p.get_int("threads");
  settings.depth = !p.has("no-depth");
  settings.look = p.get("look");
  sim::GenerateOptions options;
  options.overwrite = p.has("overwrite");
  options.resume = p.has("resume");
  if (options.overwrite && options.resume) throw UsageError("--overwrite and --resume exclude each other");
  options.max_intersections = p.get_int("max-intersections");
  if (p.has("only")) {
    options.only = list_value(p.get("only"), "only");
    std::string names;
    for (std::size_t i = 0; i < settings.intersections.size() && i < 5; ++i)
      names += (i ? ", " : "") + settings.intersections[i].name;
    if (settings.intersections.size() > 5) names += ", ...";
    for (const auto& name : options.only) {
      bool known = false;
      for (const auto& spec : settings.intersections) known = known || spec.name == name;
      if (!known)
        throw UsageError("--only: preset " + settings.preset + " has no intersection named '" + name + "' (" + names + ")");
    }
  }
  if (fs::exists(out) && !fs::is_directory(out)) throw UsageError("--out " + out + " is not a folder");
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
  const std::optional<fs::path> created = missing_ancestor(out);
  const Entries before = folder_entries(out);
  sim::GenerationReport r;
  try {
    r = sim::generate_dataset(out, settings, options);
  } catch (...) {
    if (!quiet) std::fprintf(stderr, "\n");
    remove_partial_dataset(out, created, before, options.overwrite);
    throw;
  }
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
  ArgParser p(
      "trafficloc synth preview DATASET [--out DIR] [--images N] [--only NAME]\n"
      "Writes one picture per intersection: camera images with the map projected (coloured by depth)\n"
      "and a top view of the map with the camera positions.",
      {{"out", "folder for the pictures (default: DATASET/preview)", true, ""},
       integer_option("images", "camera images per picture", "4", 1, 16),
       integer_option("panel-width", "width of each camera image in the picture (pixels)", "512", 64, 4096),
       integer_option("top-size", "size of the top view (pixels)", "576", 64, 4096),
       {"only", "only this intersection", true, ""},
       flag_option("force", "overwrite pictures that exist")},
      {1, 1, "one DATASET folder"});
  if (!p.parse(args)) return 0;
  const io::Dataset dataset(p.positional()[0]);
  const std::string out = p.has("out") ? p.get("out") : (fs::path(dataset.root()) / "preview").string();
  sim::PreviewOptions options;
  options.images = std::size_t(p.get_int("images"));
  options.panel_width = p.get_int("panel-width");
  options.top_view_size = p.get_int("top-size");
  if (p.has("only")) {
    const auto& all = dataset.index().intersections;
    if (std::none_of(all.begin(), all.end(), [&](const auto& e) { return e.name == p.get("only"); }))
      throw UsageError("--only: dataset " + p.positional()[0] + " has no intersection named '" + p.get("only") + "'");
  }
  // Every picture this run would write, checked before any is rendered.
  for (const auto& e : dataset.index().intersections) {
    if (p.has("only") && e.name != p.get("only")) continue;
    const fs::path path = fs::path(out) / (e.name + ".png");
    if (fs::exists(path) && !p.has("force")) throw UsageError(path.string() + " exists (use --force to overwrite)");
  }
  StagedOutputs outputs;
  outputs.create_folder(out);
  int pending = 0;
  std::vector<std::string> written;
  for (const auto& e : dataset.index().intersections) {
    if (p.has("only") && e.name != p.get("only")) continue;
    if (!fs::exists(fs::path(dataset.folder(e.name)) / "intersection.json")) {
      ++pending;
      continue;
    }
    const auto rec = dataset.intersection(e.name);
    const std::string path = (fs::path(out) / (e.name + ".png")).string();
    write_png(outputs.staged(path), sim::preview_intersection(dataset, rec, options));
    written.push_back(path);
  }
  if (pending > 0) std::cerr << "preview: " << pending << " intersections not generated yet, skipped\n";
  TL_CHECK(!written.empty(), "no intersection to preview" << (p.has("only") ? " named " + p.get("only") : std::string()));
  outputs.commit();
  for (const auto& path : written) std::cout << path << "\n";
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(synth, "synth", "generate synthetic intersections (LiDAR map, images, poses, tiles)", run_synth);
TRAFFICLOC_COMMAND(synth_preview, "synth preview", "pictures to check a synthetic dataset at a glance",
                   run_synth_preview);

}  // namespace trafficloc::cli
