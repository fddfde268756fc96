// `trafficloc eval compare A B`: two `eval --out` folders of the same images side by side (fp16
// against fp32, one RANSAC seed against another, a candidate model against the shipped one):
// each split's recall and medians in both, the change with a paired bootstrap interval, and
// the per-image changes.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "args.hpp"
#include "command.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/localize/eval_comparison.hpp"

namespace trafficloc::cli {
namespace {

namespace fs = std::filesystem;

// The splits both folders hold an images_<split>.csv of, in A's order (sorted by name).
std::vector<std::string> common_splits(const fs::path& a, const fs::path& b, const std::string& only) {
  std::vector<std::string> out;
  for (const auto& entry : fs::directory_iterator(a)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with("images_") || !name.ends_with(".csv")) continue;
    const std::string split = name.substr(7, name.size() - 11);
    if ((only.empty() || split == only) && fs::exists(b / name)) out.push_back(split);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void print_table(const std::string& split, const localize::EvalComparison& c) {
  std::printf("\n%s: %d images in both", split.c_str(), c.images);
  if (c.only_in_a || c.only_in_b) std::printf(" (%d only in A, %d only in B: left out)", c.only_in_a, c.only_in_b);
  std::printf("\n\n| | A | B | change (B - A) | 95 %% interval of the change |\n|---|---:|---:|---:|---|\n");
  std::printf("| RR (%%) | %.1f | %.1f | %+.1f | images only A registers %d, only B %d |\n", 100 * c.recall_a,
              100 * c.recall_b, 100 * (c.recall_b - c.recall_a), c.registered_only_a, c.registered_only_b);
  auto row = [](const char* what, const localize::MedianChange& m) {
    std::printf("| %s | %.3f | %.3f | %+.3f | %+.3f to %+.3f |\n", what, m.a, m.b, m.change, m.low, m.high);
  };
  row("median RRE euler (deg)", c.rre);
  row("median RTE (m)", c.rte);
  std::printf(
      "\nPer image, the %d with a pose in both: RRE change median %+.3f deg (its size %.3f), RTE change "
      "median %+.3f m (its size %.3f); better %d, worse %d, unchanged %d.\n",
      c.with_pose_in_both, c.rre_per_image.signed_median, c.rre_per_image.size_median, c.rte_per_image.signed_median,
      c.rte_per_image.size_median, c.better, c.worse, c.unchanged);
}

nlohmann::json to_json(const std::string& split, const localize::EvalComparison& c) {
  auto median = [](const localize::MedianChange& m) {
    return nlohmann::json{{"a", m.a}, {"b", m.b}, {"change", m.change}, {"low", m.low}, {"high", m.high}};
  };
  auto per_image = [](const localize::PerImageChange& p) {
    return nlohmann::json{{"signed_median", p.signed_median}, {"size_median", p.size_median}};
  };
  return {{"split", split},
          {"images", c.images},
          {"only_in_a", c.only_in_a},
          {"only_in_b", c.only_in_b},
          {"recall_a", c.recall_a},
          {"recall_b", c.recall_b},
          {"registered_only_a", c.registered_only_a},
          {"registered_only_b", c.registered_only_b},
          {"median_rre_euler_deg", median(c.rre)},
          {"median_rte_m", median(c.rte)},
          {"with_pose_in_both", c.with_pose_in_both},
          {"per_image_rre_euler_deg", per_image(c.rre_per_image)},
          {"per_image_rte_m", per_image(c.rte_per_image)},
          {"better", c.better},
          {"worse", c.worse},
          {"unchanged", c.unchanged}};
}

int run_eval_compare(const Args& args) {
  ArgParser p(
      "trafficloc eval compare A B [--split NAME] [--bootstrap N] [--seed S] [--json]\n"
      "Two `eval --out` folders of the same images side by side: each split's RR and median errors in both,\n"
      "their change (B - A) with a 95 % paired bootstrap interval over the images, and the per-image changes\n"
      "(the median of the signed change says whether B moves the poses one way).",
      {{"split", "only this split (default: every split both folders hold)", true, ""},
       integer_option("bootstrap", "bootstrap resamples of the images", "2000", 1, 1000000),
       integer_option("seed", "seed of the resampling", "1", 0),
       flag_option("json", "print JSON instead of tables")},
      {2, 2, "two eval --out folders"});
  if (!p.parse(args)) return 0;
  const fs::path a = p.positional()[0], b = p.positional()[1];
  for (const fs::path& d : {a, b})
    if (!fs::is_directory(d)) throw UsageError("no such folder " + d.string() + " (give two eval --out folders)");
  const std::vector<std::string> splits = common_splits(a, b, p.get("split"));
  if (splits.empty())
    throw Error("no images_<split>.csv " +
                (p.get("split").empty() ? std::string("") : "of split " + p.get("split") + " ") + "in both " +
                a.string() + " and " + b.string());
  localize::ComparisonOptions o;
  o.bootstrap_samples = p.get_int("bootstrap");
  o.seed = std::uint64_t(p.get_integer("seed"));
  nlohmann::json out = nlohmann::json::array();
  if (!p.has("json")) std::printf("eval compare: A %s, B %s\n", a.string().c_str(), b.string().c_str());
  for (const std::string& split : splits) {
    const std::string file = "images_" + split + ".csv";
    const localize::EvalComparison c = localize::compare_evaluations(
        localize::read_image_errors_csv((a / file).string()), localize::read_image_errors_csv((b / file).string()), o);
    if (p.has("json"))
      out.push_back(to_json(split, c));
    else
      print_table(split, c);
  }
  if (p.has("json")) std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(eval_compare, "eval compare",
                   "two evaluations of the same images side by side, with bootstrap intervals", run_eval_compare);

}  // namespace trafficloc::cli
