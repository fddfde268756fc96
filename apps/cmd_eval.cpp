// `trafficloc eval`: the paper's Table 1 of the localization path over dataset splits.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "args.hpp"
#include "localize_options.hpp"
#include "backend_choice.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/localize/evaluation.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/pose/results_table.hpp"

namespace trafficloc::cli {
namespace {

namespace fs = std::filesystem;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  f.close();
  TL_CHECK(f.good(), "cannot write " << path);
}

int run_eval(const Args& args) {
  ArgParser p(
      "trafficloc eval --data DIR --split T1-T7|T1-T7_hard|T10|val|all [--model FILE] [--focal gt|estimated] "
      "[options]\n"
      "Localizes every image of a split without ground truth, then compares with the ground truth: median\n"
      "RRE (the paper's Euler sum and the geodesic angle), median RTE, RR (RRE < 10 deg and RTE < 5 m), means,\n"
      "runtime per image, and how well the verdict flags failures. 'val' is the held-out images of the train\n"
      "intersections (for choosing models; the test splits are for reporting).",
      with_options(
          {{"data", "dataset folder", true, ""},
           {"split", "T1-T7, T1-T7_hard, T10, val, all (every split but train) or another split of the dataset", true,
            "all"},
           {"model", "model file (default: the shipped models/trafficloc_edge.model)", true, ""},
           choice_option("focal", "gt (the images' intrinsics) or estimated", "gt", {"gt", "estimated"}),
           integer_option("every", "evaluate every K-th image", "1", 1),
           {"out", "folder for results.md, results.json, images_<split>.csv, hypotheses_<split>.csv, cdf.png", true,
            ""},
           flag_option("force", "write into an existing --out folder"),
           choice_option("tiles",
                         "ranked (by the network, as localize does) or gt (the tiles the ground truth associates with "
                         "each image: the paper's protocol)",
                         "ranked", {"ranked", "gt"}),
           flag_option("allow-missing",
                       "evaluate the intersections present when some of a split's are missing (listed in the results)"),
           choice_option("backend", "cpu or vulkan", "cpu", {"cpu", "vulkan"}),
           device_option(),
           device_profile_option(),
           precision_option(),
           threads_option(),
           flag_option("quiet", "no progress lines")},
          localize_option_specs()));
  if (!p.parse(args)) return 0;
  if (p.get("data").empty()) throw UsageError("--data DIR is required");
  const std::string focal = p.get("focal");
  const int every = p.get_int("every");
  const std::string out = p.get("out");
  if (!out.empty() && fs::exists(out) && !fs::is_directory(out)) throw UsageError("--out " + out + " is not a folder");
  if (!out.empty() && fs::exists(out) && !fs::is_empty(out) && !p.has("force"))
    throw UsageError("--out " + out + " exists and is not empty (use --force to write into it)");
  // all: every split of the dataset but train (T1-T7, T1-T7_hard, T10 for generated ones).
  const std::vector<std::string> splits = localize::evaluation_splits_of(p.get("data"), p.get("split"));

  const localize::LocalizeOptions lo = localize_options_from(p);  // its usage errors before the work
  const bool allow_missing = p.has("allow-missing");
  for (const std::string& split : splits)  // fail early
    localize::split_images(p.get("data"), split, every, 8, allow_missing);
  // The output files are staged now: an --out that cannot be written fails before the work.
  StagedOutputs outputs;                      // all the files or none
  std::map<std::string, std::string> staged;  // file name in --out -> temporary path
  if (!out.empty()) {
    outputs.create_folder(out);
    std::vector<std::string> files = {"results.md", "results.json", "cdf.png"};
    for (const std::string& split : splits) {
      files.push_back("images_" + split + ".csv");
      files.push_back("hypotheses_" + split + ".csv");
    }
    for (const std::string& f : files) staged[f] = outputs.staged(fs::path(out) / f);
  }
  auto backend = make_backend(p.get("backend"), vulkan_options(p), p.get_int("threads"));
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");
  const auto net = model::load_model(*backend, model_path, precision_of(p));
  std::vector<localize::EvalResult> results;
  std::vector<SplitSummary> summaries;
  const bool quiet = p.has("quiet");
  for (const std::string& split : splits) {
    localize::EvalOptions o;
    o.data = p.get("data");
    o.split = split;
    o.gt_focal = focal == "gt";
    o.every = every;
    o.allow_missing = allow_missing;
    o.gt_tiles = p.get("tiles") == "gt";
    o.localize = lo;
    const double t0 = now_ms();
    if (!quiet)
      o.progress = [&](int done, int total) {
        const double el = (now_ms() - t0) / 1000;
        std::fprintf(stderr, "\reval %s: %d/%d images  %.1f s/image  eta %.0f s   ", split.c_str(), done, total, el / done,
                     el / done * (total - done));
      };
    results.push_back(localize::evaluate(*net, o));
    if (!quiet) std::fprintf(stderr, "\n");
    if (!results.back().missing.empty())
      std::fprintf(stderr, "eval: WARNING: split %s covers only the intersections present: %s missing\n", split.c_str(),
                   joined(results.back().missing).c_str());
    summaries.push_back(results.back().summary);
  }
  std::string md = results_table_markdown(summaries);
  md +=
      "\n| split | runtime per image (ms) | real failures | flagged (verdict not ok) | precision | recall | "
      "registered among the hypotheses (oracle) |\n|---|---|---|---|---|---|---|\n";
  for (const auto& r : results)
    md += format("| %s | %.0f | %d | %d | %.2f | %.2f | %d of %zu |\n", r.summary.split.c_str(), r.mean_runtime_ms,
                 r.verdict.real_failures, r.verdict.flagged, r.verdict.precision(), r.verdict.recall(),
                 r.oracle_registered, r.images.size());
  for (const auto& r : results)
    if (!r.missing.empty())
      md += "\n**Split " + r.summary.split + " is incomplete**: missing from the dataset: " + joined(r.missing) + "\n";
  const std::vector<localize::CameraGroup> cameras = localize::camera_groups(results);
  md += "\nBy camera height and pitch:\n\n" + localize::camera_groups_markdown(cameras);
  std::vector<localize::FloorSummary> floors;
  for (const auto& r : results) floors.push_back(localize::summarise_floor(r));
  md +=
      "\nThe back-end against its floor: Levenberg-Marquardt from the true pose on the matches within the inlier "
      "threshold of their true projection (the best pose the matches support):\n\n" +
      localize::pose_floor_markdown(floors);
  std::string settings = format(
      "top-tiles %d, frustum-threshold %g, min-groups %d, reprojection-threshold %g, sampling %s, final-solve %s",
      lo.top_tiles, lo.frustum_threshold, lo.min_groups, lo.reprojection_threshold, p.get("sampling").c_str(),
      p.get("final-solve").c_str());
  settings += format(
      ", pose-choice %s, hypotheses %d, frustum-weight %g, guided %s, camera prior %s", p.get("pose-choice").c_str(),
      lo.hypotheses.max_hypotheses, lo.score.frustum_weight, lo.guided.refine ? "on" : "off",
      lo.prior.enabled
          ? format("roll <= %g, pitch %g to %g, height %g to %g m", lo.prior.max_roll_deg, lo.prior.min_pitch_deg,
                   lo.prior.max_pitch_deg, lo.prior.min_height, lo.prior.max_height)
                .c_str()
          : "off");
  settings += format(", ransac-seed %llu", static_cast<unsigned long long>(lo.seed));
  std::printf("model %s, focal %s, tiles %s, every %d\n%s\n\n%s", model_path.c_str(), focal.c_str(),
              p.get("tiles").c_str(), every, settings.c_str(), md.c_str());
  if (!out.empty()) {
    write_text(staged.at("results.md"), md);
    nlohmann::json j = nlohmann::json::parse(results_table_json(summaries));
    nlohmann::json extra = nlohmann::json::array();
    for (std::size_t i = 0; i < results.size(); ++i) {
      const localize::EvalResult& r = results[i];
      const localize::FloorSummary& floor = floors[i];
      extra.push_back({{"split", r.summary.split},
                       {"runtime_ms", r.mean_runtime_ms},
                       {"missing_intersections", r.missing},
                       {"verdict",
                        {{"real_failures", r.verdict.real_failures},
                         {"flagged", r.verdict.flagged},
                         {"precision", r.verdict.precision()},
                         {"recall", r.verdict.recall()}}},
                       {"oracle_registered", r.oracle_registered},
                       {"floor",
                        {{"median_right_matches", floor.median_right_matches},
                         {"right_share_of_inliers", floor.right_share_of_inliers},
                         {"registration_recall", floor.floor.registration_recall},
                         {"median_rre_euler_deg", floor.floor.rre_euler_deg.median},
                         {"median_rte_m", floor.floor.rte_m.median}}}});
    }
    nlohmann::json camera_rows = nlohmann::json::array();
    for (const auto& g : cameras)
      camera_rows.push_back({{"split", g.summary.split}, {"camera_height_m", g.height_m}, {"camera_pitch_deg", g.pitch_deg},
                             {"images", g.summary.images}, {"registration_recall", g.summary.registration_recall},
                             {"no_pose", g.summary.failures}, {"median_rre_euler_deg", g.summary.rre_euler_deg.median},
                             {"median_rte_m", g.summary.rte_m.median}});
    write_text(staged.at("results.json"), nlohmann::json{{"model", model_path},
                                                         {"focal", focal},
                                                         {"tiles", p.get("tiles")},
                                                         {"every", every},
                                                         {"localize", settings},
                                                         {"table", j},
                                                         {"splits", extra},
                                                         {"cameras", camera_rows}}
                                                  .dump(2) +
                                              "\n");
    for (const auto& r : results) {
      localize::write_image_csv(staged.at("images_" + r.summary.split + ".csv"), r.images);
      localize::write_hypotheses_csv(staged.at("hypotheses_" + r.summary.split + ".csv"), r.images);
    }
    localize::write_cdf_plot(staged.at("cdf.png"), results);
    outputs.commit();
  }
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(eval, "eval", "the paper's Table 1 of the localization path over dataset splits", run_eval);

}  // namespace trafficloc::cli
