// `trafficloc bench pose`: robust PnP on seeded synthetic problems (1000 matches, 1 px noise,
// 30/60/90 % outliers) for the project's solvers side by side with OpenCV's solvePnPRansac
// called with its defaults; dense problems as a dense map gives (100,000 correct matches plus
// as many outliers, and 20,000 correct among 200,000 matches) for the project's solvers; plus
// farthest point sampling of 20480 points against PCL's FarthestPointSampling on the same cloud.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "args.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "trafficloc/geometry/fps.hpp"
#include "trafficloc/pose/focal_search.hpp"
#include "trafficloc/pose/metrics.hpp"
#include "trafficloc/pose/opencv_baseline.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"
#include "trafficloc/pose/synthetic.hpp"

namespace trafficloc::cli {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct MethodRow {
  std::string method;
  int matches = 0;
  double outliers = 0, noise = 0;
  int problems = 0, successes = 0;
  double median_rre_deg = 0, median_rte_m = 0, median_ms = 0;
  double max_rre_deg = 0, max_rte_m = 0;  // the worst problem
  double median_focal_error_pct = -1;  // unknown-focal rows only
};

// Success: the tightest accuracy bucket of the metrics (RRE < 1 deg and RTE < 0.1 m).
bool success(const PoseErrors& e) { return e.rre_euler_deg < 1.0 && e.rte_m < 0.1; }

template <class Solve>
MethodRow run_method(const std::string& name, const SyntheticPnpOptions& setup, int problems,
                     std::uint64_t seed, Solve solve) {
  MethodRow row{name, setup.matches, setup.outlier_ratio, setup.pixel_noise, problems};
  std::vector<double> rre, rte, ms, focal_err;
  for (int k = 0; k < problems; ++k) {
    const auto p = make_synthetic_pnp_problem(setup, seed + std::uint64_t(k));
    const double t0 = now_ms();
    const PoseEstimate e = solve(p, seed + std::uint64_t(k));
    ms.push_back(now_ms() - t0);
    if (!e.ok()) {  // a failure counts as an infinite error in the medians
      rre.push_back(kInf);
      rte.push_back(kInf);
      focal_err.push_back(kInf);
      continue;
    }
    const PoseErrors err = pose_errors(p.T_cam_world, e.T_cam_world);
    rre.push_back(err.rre_euler_deg);
    rte.push_back(err.rte_m);
    focal_err.push_back(100.0 * std::abs(e.focal / p.K.fx - 1.0));
    row.successes += success(err);
  }
  row.median_rre_deg = median(rre);
  row.median_rte_m = median(rte);
  row.max_rre_deg = *std::max_element(rre.begin(), rre.end());
  row.max_rte_m = *std::max_element(rte.begin(), rte.end());
  row.median_ms = median(ms);
  if (name.find("unknown focal") != std::string::npos) row.median_focal_error_pct = median(focal_err);
  return row;
}

struct FpsRow {
  int points = 0, centres = 0;
  double ours_ms = 0, pcl_ms = 0;
  bool identical = false;
};

FpsRow time_fps(const std::vector<Eigen::Vector3f>& cloud, int centres, int reps) {
  FpsRow row{int(cloud.size()), centres};
  std::vector<double> ours, pcl;
  std::vector<std::uint32_t> a, b;
  for (int r = 0; r < reps; ++r) {
    double t0 = now_ms();
    b = farthest_point_sampling_pcl(cloud, std::size_t(centres), unsigned(r + 1));
    pcl.push_back(now_ms() - t0);
    t0 = now_ms();
    a = farthest_point_sampling_from(cloud, std::size_t(centres), b[0]);  // same start point
    ours.push_back(now_ms() - t0);
  }
  row.ours_ms = median(ours);
  row.pcl_ms = median(pcl);
  row.identical = a == b;
  return row;
}

PoseEstimate lo_ransac(const SyntheticPnpProblem& p, std::uint64_t s) {
  return estimate_pose(p.pixels, p.points, p.K, {.estimator = PnpEstimator::lo_ransac, .seed = s});
}

PoseEstimate epnp_ransac(const SyntheticPnpProblem& p, std::uint64_t s) {
  return estimate_pose(p.pixels, p.points, p.K, {.estimator = PnpEstimator::opencv_epnp, .seed = s});
}

PoseEstimate unknown_focal(const SyntheticPnpProblem& p, std::uint64_t s) {
  FocalSearchOptions fo;
  fo.pnp.seed = s;
  return estimate_pose_unknown_focal(p.pixels, p.points, p.K.width, p.K.height, fo).pose;
}

std::string cell(double v, const char* fmt) { return std::isfinite(v) ? format(fmt, v) : "inf"; }

void print_table(const std::vector<MethodRow>& rows) {
  std::cout << format("| %7s | %-8s | %5s | %-38s | %8s | %7s | %10s | %10s | %10s | %10s | %9s | %9s |\n",
                      "matches", "outliers", "noise", "method", "problems", "success", "med RRE deg",
                      "max RRE deg", "med RTE m", "max RTE m", "median ms", "focal err");
  std::cout << "|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : rows)
    std::cout << format("| %7d | %7.0f%% | %5.1f | %-38s | %8d | %6.0f%% | %10s | %10s | %10s | %10s | %9.1f | %9s |\n",
                        r.matches, 100 * r.outliers, r.noise, r.method.c_str(), r.problems,
                        100.0 * r.successes / r.problems, cell(r.median_rre_deg, "%.5f").c_str(),
                        cell(r.max_rre_deg, "%.5f").c_str(), cell(r.median_rte_m, "%.5f").c_str(),
                        cell(r.max_rte_m, "%.5f").c_str(), r.median_ms,
                        r.median_focal_error_pct < 0
                            ? "-"
                            : (cell(r.median_focal_error_pct, "%.3f") + "%").c_str());
}

int run_bench_pose(const Args& args) {
  ArgParser parser(
      "trafficloc bench pose [options]",
      {integer_option("problems", "synthetic problems per outlier ratio", "20", 1),
       integer_option("focal-problems", "problems per ratio for the unknown-focal solver (0: skip)", "5", 0),
       integer_option("dense-problems", "dense problems per case (0: skip the dense cases)", "3", 0),
       integer_option("dense-focal-problems", "dense problems for the unknown-focal solver (0: skip)", "1", 0),
       integer_option("dense-matches", "correct matches of the dense 50 % outlier case", "100000", 10),
       integer_option("seed", "seed of the first problem", "1", 0),
       integer_option("fps-reps", "repetitions of each FPS timing (median reported)", "5", 1),
       flag_option("json", "print JSON instead of tables")});
  if (!parser.parse(args)) return 0;
  const int problems = parser.get_int("problems");
  const int focal_problems = parser.get_int("focal-problems");
  const int dense_problems = parser.get_int("dense-problems");
  const int dense_focal_problems = parser.get_int("dense-focal-problems");
  const int dense_matches = parser.get_int("dense-matches");
  const int reps = parser.get_int("fps-reps");
  const int seed_arg = parser.get_int("seed");
  const auto seed = std::uint64_t(seed_arg);
  const bool json = parser.has("json");

  std::vector<MethodRow> rows;
  for (double outliers : {0.3, 0.6, 0.9}) {
    const SyntheticPnpOptions setup{.matches = 1000, .outlier_ratio = outliers, .pixel_noise = 1.0};
    rows.push_back(run_method("trafficloc LO-RANSAC (P3P) + LM", setup, problems, seed, lo_ransac));
    rows.push_back(run_method("trafficloc EPnP-RANSAC (OpenCV) + LM", setup, problems, seed, epnp_ransac));
    rows.push_back(run_method("OpenCV solvePnPRansac, defaults", setup, problems, seed,
                              [](const SyntheticPnpProblem& p, std::uint64_t s) {
                                return estimate_pose_opencv_defaults(p.pixels, p.points, p.K, s);
                              }));
    if (focal_problems > 0)
      rows.push_back(run_method("trafficloc unknown focal", setup, focal_problems, seed, unknown_focal));
  }

  // Dense matches: every correct match paired with an outlier (50 %), and a tenth as many
  // correct matches among as many matches in all (90 %); 1 px noise, and 4 px, where many correct
  // matches sit near the 8 px threshold.
  std::vector<MethodRow> dense_rows;
  if (dense_problems > 0)
    for (double noise : {1.0, 4.0}) {
      const SyntheticPnpOptions half{.matches = 2 * dense_matches, .outlier_ratio = 0.5, .pixel_noise = noise};
      const SyntheticPnpOptions tenth{.matches = 2 * dense_matches, .outlier_ratio = 0.9, .pixel_noise = noise};
      dense_rows.push_back(run_method("trafficloc LO-RANSAC (P3P) + LM", half, dense_problems, seed, lo_ransac));
      dense_rows.push_back(run_method("trafficloc LO-RANSAC (P3P) + LM", tenth, dense_problems, seed, lo_ransac));
      if (dense_focal_problems > 0 && noise == 1.0)
        dense_rows.push_back(run_method("trafficloc unknown focal", half, dense_focal_problems, seed, unknown_focal));
    }

  // FPS on a tile-like cloud: 20480 points in a 50 m x 50 m x 10 m box.
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Eigen::Vector3f> cloud(20480);
  for (auto& p : cloud) p = {50.f * u(rng), 50.f * u(rng), 10.f * u(rng)};
  std::vector<FpsRow> fps_rows = {time_fps(cloud, 1280, reps), time_fps(cloud, 512, reps)};

  if (json) {
    nlohmann::json out;
    auto finite = [](double v) { return std::isfinite(v) ? v : -1.0; };
    auto to_json = [&](const std::vector<MethodRow>& rs) {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& r : rs) {
        nlohmann::json j = {{"method", r.method},
                            {"matches", r.matches},
                            {"outlier_ratio", r.outliers},
                            {"pixel_noise", r.noise},
                            {"problems", r.problems},
                            {"success_rate", double(r.successes) / r.problems},
                            {"median_rre_deg", finite(r.median_rre_deg)},
                            {"max_rre_deg", finite(r.max_rre_deg)},
                            {"median_rte_m", finite(r.median_rte_m)},
                            {"max_rte_m", finite(r.max_rte_m)},
                            {"median_time_ms", r.median_ms}};
        if (r.median_focal_error_pct >= 0) j["median_focal_error_pct"] = finite(r.median_focal_error_pct);
        a.push_back(j);
      }
      return a;
    };
    out["pnp"] = to_json(rows);
    out["pnp_dense"] = to_json(dense_rows);
    out["pnp_setup"] = {{"image", "1920x1080, hfov 90"},
                        {"success", "RRE_euler < 1 deg and RTE < 0.1 m"},
                        {"failed_solves", "count as infinite error (-1 in JSON when the median is)"}};
    out["fps"] = nlohmann::json::array();
    for (const auto& f : fps_rows)
      out["fps"].push_back({{"points", f.points},
                            {"centres", f.centres},
                            {"trafficloc_ms", f.ours_ms},
                            {"pcl_ms", f.pcl_ms},
                            {"speedup_vs_pcl", f.pcl_ms / f.ours_ms},
                            {"identical_selection", f.identical}});
    std::cout << out.dump(2) << "\n";
    return 0;
  }

  std::cout << "PnP: 1920x1080 hfov 90, seeded problems, 8 px inlier threshold; success = RRE "
               "(Euler sum) < 1 deg and RTE < 0.1 m; failures count as infinite error\n\n";
  print_table(rows);
  if (!dense_rows.empty()) {
    std::cout << "\nDense matches (as a dense map gives)\n\n";
    print_table(dense_rows);
  }
  std::cout << "\nFarthest point sampling (one core, median of " << reps
            << " runs, same start point; the network needs 20480 -> 1280 well under 50 ms)\n\n";
  std::cout << "| points | centres | trafficloc ms | PCL ms | speed-up | same selection |\n"
               "|---:|---:|---:|---:|---:|---|\n";
  for (const auto& f : fps_rows)
    std::cout << format("| %d | %d | %.2f | %.2f | %.1fx | %s |\n", f.points, f.centres,
                        f.ours_ms, f.pcl_ms, f.pcl_ms / f.ours_ms, f.identical ? "yes" : "no");
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(bench_pose, "bench pose",
                   "PnP-RANSAC and FPS on synthetic problems vs OpenCV and PCL", run_bench_pose);

}  // namespace trafficloc::cli
