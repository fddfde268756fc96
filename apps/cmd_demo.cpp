// `trafficloc demo`: the whole product in one command. Generates a synthetic intersection the
// model has never seen, localizes its test cameras with the shipped model, prints each pose
// error against the known pose and a summary, and writes the overlay pictures.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "args.hpp"
#include "backend_choice.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/localize/evaluation.hpp"
#include "trafficloc/localize/overlay.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/pose/results_table.hpp"
#include "trafficloc/sim/dataset_generator.hpp"
#include "trafficloc/sim/world_style.hpp"

namespace trafficloc::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMarker = "demo.json";  // marks a folder this command wrote
// Everything the demo writes into --out besides its marker.
constexpr const char* kOutputs[] = {"dataset", "overlays", "results.md", "images.csv"};

// One test intersection of the paper preset (its test captures only), from `seed`.
sim::GeneratorSettings demo_settings(const std::string& style, std::uint64_t seed, int threads) {
  sim::GeneratorSettings s = sim::preset_settings("paper", seed);
  std::vector<sim::IntersectionSpec> kept;
  for (sim::IntersectionSpec spec : s.intersections)
    if (spec.style == style && (spec.role == "test" || spec.role == "test_unseen")) {
      spec.role = "test";
      spec.splits = {sim::Split::test};
      kept.push_back(spec);
      break;
    }
  TL_CHECK(!kept.empty(), "demo: the paper preset has no test intersection of style '" << style << "'");
  s.intersections = kept;
  s.threads = threads;
  return s;
}

std::string style_names() {
  std::string names;
  for (const auto& st : sim::world_styles()) names += (names.empty() ? "" : ", ") + st.name;
  return names;
}

int run_demo(const Args& args) {
  ArgParser p(
      "trafficloc demo [--out DIR] [--style NAME] [--seed N] [--every K] [--model FILE] [options]\n"
      "Generates a synthetic intersection that no model has seen (the paper preset's capture protocol, a\n"
      "seed of its own), localizes every K-th of its test cameras with the model, prints each pose error\n"
      "against the known pose and a summary (the paper's metrics), and writes one overlay picture per\n"
      "camera (the map projected with the estimated pose above the image and its matches).",
      {{"out", "output folder (dataset/, overlays/, results.md, images.csv)", true, "trafficloc_demo"},
       {"style", "world style of the intersection: " + style_names(), true, "old_town"},
       integer_option("seed", "seed of the generated intersection (the paper preset's data uses 1)", "7", 0),
       integer_option("every", "localize every K-th test camera (288 in all)", "9", 1),
       {"model", "model file (default: the shipped models/trafficloc_edge.model)", true, ""},
       choice_option("backend", "cpu or vulkan", "cpu", {"cpu", "vulkan"}),
       device_option(),
       device_profile_option(),
       precision_option(),
       threads_option(),
       flag_option("force", "write into an existing --out folder that this command did not make")});
  if (!p.parse(args)) return 0;
  const fs::path out = p.get("out");
  const std::string style = p.get("style");
  const auto seed = std::uint64_t(p.get_int("seed"));
  const int every = p.get_int("every");
  const int threads = p.get_int("threads");
  if (fs::exists(out) && !fs::is_directory(out)) throw UsageError("--out " + out.string() + " is not a folder");
  const bool made_by_demo = fs::exists(out / kMarker);
  if (fs::exists(out) && !fs::is_empty(out) && !made_by_demo) {
    if (!p.has("force"))
      throw UsageError("--out " + out.string() +
                       " exists and was not made by `trafficloc demo` (use --force to write into it)");
    // --force writes beside what the folder holds, never over it: the demo replaces only what
    // it wrote itself (its marker says so).
    for (const char* own : kOutputs)
      if (fs::exists(out / own))
        throw UsageError(
            "--out " + out.string() + " already holds " + (out / own).string() +
            ", which `trafficloc demo` did not write; --force never replaces it (move it or choose another --out)");
  }
  const sim::GeneratorSettings settings = demo_settings(style, seed, threads > 0 ? threads : 2);

  // The model first: a missing or broken model file should fail before minutes of generation.
  auto backend = make_backend(p.get("backend"), vulkan_options(p), threads);
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");
  const auto net = model::load_model(*backend, model_path, precision_of(p));

  fs::create_directories(out);
  std::ofstream(out / kMarker) << nlohmann::json{{"style", style}, {"seed", seed}}.dump() << "\n";
  const fs::path data = out / "dataset";
  sim::GenerateOptions go;
  const bool same = fs::exists(data / "dataset.json") && [&] {
    std::ifstream f(data / "dataset.json");
    const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
    return !j.is_discarded() && j.contains("settings") &&
           j["settings"] == nlohmann::json::parse(sim::settings_json(settings), nullptr, false);
  }();
  go.resume = same;         // reuse a finished (or interrupted) generation of the same intersection
  go.overwrite = !same;     // the demo's own dataset of another style or seed
  const std::string name = settings.intersections.front().name;
  std::printf("demo: intersection %s (style %s, seed %llu), model %s\n", name.c_str(), style.c_str(),
              static_cast<unsigned long long>(seed), model_path.c_str());
  const double t_gen = now_ms();
  const bool tty = isatty(fileno(stderr));
  std::size_t last_quarter = 0;
  go.progress = [&](const sim::GenerationProgress& g) {
    const std::size_t quarter = g.images_total ? 4 * g.images_done / g.images_total : 4;
    if (tty)
      std::fprintf(stderr, "\rdemo: generating %zu/%zu images  %.0f s   ", g.images_done, g.images_total, g.elapsed_s);
    else if (quarter > last_quarter)  // a log gets a line per quarter, not one per image
      std::fprintf(stderr, "demo: generated %zu/%zu images  %.0f s\n", g.images_done, g.images_total, g.elapsed_s);
    last_quarter = quarter;
  };
  const sim::GenerationReport gen = sim::generate_dataset(data.string(), settings, go);
  if (gen.generated && tty) std::fprintf(stderr, "\n");
  std::printf("demo: dataset %s (%s, %.0f s)\n\n", data.string().c_str(), gen.generated ? "generated" : "reused",
              (now_ms() - t_gen) / 1000);

  fs::create_directories(out / "overlays");
  localize::EvalOptions eo;
  eo.data = data.string();
  eo.split = "T1-T7";
  eo.every = every;
  std::printf("%-28s %6s %6s %5s %10s %9s  %-9s %8s %7s\n", "camera", "yaw", "pitch", "h", "RRE (deg)", "RTE (m)",
              "verdict", "inliers", "time");
  const io::Dataset ds(data.string());
  const io::IntersectionRecord rec = ds.intersection(name);
  eo.on_image = [&](const localize::ImageResult& r, const localize::Localization& loc, const RgbImage& image,
                    const PointCloud& map) {
    const io::ImageRecord& ir = rec.images[std::size_t(r.image)];
    const std::string cam = fs::path(ir.image).stem().string();
    if (r.errors)
      std::printf("%-28s %6.0f %6.0f %5.1f %10.2f %9.2f  %-9s %4d/%-3d %6.2fs\n", (r.intersection + "/" + cam).c_str(),
                  ir.yaw_deg, ir.pitch_deg, ir.height, r.errors->rre_euler_deg, r.errors->rte_m, r.verdict.c_str(),
                  r.inliers, r.matches, r.times.total_ms / 1000);
    else
      std::printf("%-28s %6.0f %6.0f %5.1f %10s %9s  %-9s %4d/%-3d %6.2fs\n", (r.intersection + "/" + cam).c_str(), ir.yaw_deg,
                  ir.pitch_deg, ir.height, "-", "-", r.verdict.c_str(), r.inliers, r.matches, r.times.total_ms / 1000);
    std::fflush(stdout);
    write_png((out / "overlays" / (cam + ".png")).string(), localize::overlay_picture(image, map, loc));
  };
  const localize::EvalResult res = localize::evaluate(*net, eo);
  SplitSummary s = res.summary;
  s.split = name;
  const std::string md = results_table_markdown({s});
  std::printf("\n%s\nregistered (RRE < 10 deg, RTE < 5 m): %d of %zu cameras; %.2f s per camera\n", md.c_str(),
              int(std::lround(s.registration_recall * double(res.images.size()))), res.images.size(),
              res.mean_runtime_ms / 1000);
  std::ofstream(out / "results.md") << md;
  localize::write_image_csv((out / "images.csv").string(), res.images);
  std::printf("overlays: %s\n", (out / "overlays").string().c_str());
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(demo, "demo", "generate an unseen intersection, localize its cameras, print the errors, write pictures",
                   run_demo);

}  // namespace trafficloc::cli
