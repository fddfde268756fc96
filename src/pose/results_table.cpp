#include "trafficloc/pose/results_table.hpp"

#include <iomanip>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

std::string format_fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

namespace {

std::string bucket_name(const AccuracyBucket& b) {
  return format_fixed(b.max_rre_deg, 0) + "deg/" + format_fixed(b.max_rte_m, 2) + "m";
}

}  // namespace

std::string results_table_markdown(const std::vector<SplitSummary>& splits) {
  std::ostringstream os;
  os << "| split | images | failed | RR (%) | median RRE euler (deg) | median RRE geodesic "
        "(deg) | median RTE (m) | median centre error (m) | mean RRE euler (deg) | mean RTE (m)";
  const auto buckets = splits.empty() ? default_accuracy_buckets() : splits.front().buckets;
  for (const auto& b : buckets) os << " | " << bucket_name(b) << " (%)";
  os << " |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:";
  for (std::size_t b = 0; b < buckets.size(); ++b) os << "|---:";
  os << "|\n";
  for (const auto& s : splits) {
    os << "| " << s.split << " | " << s.images << " | " << s.failures << " | "
       << format_fixed(100 * s.registration_recall, 1) << " | " << format_fixed(s.rre_euler_deg.median, 3)
       << " | " << format_fixed(s.rre_geodesic_deg.median, 3) << " | " << format_fixed(s.rte_m.median, 3)
       << " | " << format_fixed(s.centre_error_m.median, 3) << " | " << format_fixed(s.rre_euler_deg.mean, 3)
       << " | " << format_fixed(s.rte_m.mean, 3);
    for (std::size_t b = 0; b < buckets.size(); ++b)
      os << " | " << format_fixed(b < s.bucket_fraction.size() ? 100 * s.bucket_fraction[b] : 0.0, 1);
    os << " |\n";
  }
  if (!splits.empty())
    os << "\nRR: RRE (sum of absolute Euler angles) < " << splits.front().thresholds.max_rre_deg
       << " deg and RTE (|t_gt - t_pred|) < " << splits.front().thresholds.max_rte_m
       << " m; failed images count as not registered; medians over images with a pose.\n";
  return os.str();
}

std::string results_table_json(const std::vector<SplitSummary>& splits) {
  nlohmann::json rows = nlohmann::json::array();
  auto summary = [](const ErrorSummary& e) {
    return nlohmann::json{{"median", e.median}, {"mean", e.mean}};
  };
  for (const auto& s : splits) {
    nlohmann::json buckets = nlohmann::json::array();
    for (std::size_t b = 0; b < s.buckets.size(); ++b)
      buckets.push_back({{"max_rre_deg", s.buckets[b].max_rre_deg},
                         {"max_rte_m", s.buckets[b].max_rte_m},
                         {"fraction", b < s.bucket_fraction.size() ? s.bucket_fraction[b] : 0.0}});
    rows.push_back({{"split", s.split},
                    {"images", s.images},
                    {"failures", s.failures},
                    {"registration_recall", s.registration_recall},
                    {"recall_max_rre_deg", s.thresholds.max_rre_deg},
                    {"recall_max_rte_m", s.thresholds.max_rte_m},
                    {"rre_euler_deg", summary(s.rre_euler_deg)},
                    {"rre_geodesic_deg", summary(s.rre_geodesic_deg)},
                    {"rte_m", summary(s.rte_m)},
                    {"centre_error_m", summary(s.centre_error_m)},
                    {"accuracy_buckets", buckets}});
  }
  return nlohmann::json{{"splits", rows}}.dump(2) + "\n";
}

void write_results_table(const std::string& path, const std::vector<SplitSummary>& splits) {
  const std::string ext = std::filesystem::path(path).extension().string();
  std::string text;
  if (ext == ".md")
    text = results_table_markdown(splits);
  else if (ext == ".json")
    text = results_table_json(splits);
  else
    throw Error("write_results_table: '" + path + "': expected a .md or .json file");
  std::ofstream f(path);
  TL_CHECK(f.good(), "write_results_table: cannot open '" << path << "'");
  f << text;
  TL_CHECK(f.good(), "write_results_table: cannot write '" << path << "'");
}

}  // namespace trafficloc
