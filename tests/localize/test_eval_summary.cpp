// eval's numbers against hand computation: the summary of a made-up result set
// (odd count, entries exactly at the recall thresholds, failures, an all-failed
// split) and its results table; then a real evaluation of the fixture's train
// images, whose summary, verdict counts, runtime and per-image CSV are
// recomputed here from the per-image results.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "localize_fixture.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/localize/evaluation.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/pose/results_table.hpp"

namespace trafficloc::localize {
namespace {

namespace fs = std::filesystem;

TEST(localize, EvalSummaryOfAFakeResultSet) {
  // {RRE euler, RRE geodesic, RTE, centre error}; RR needs RRE < 10 and RTE < 5
  // (strictly).
  const std::vector<std::optional<PoseErrors>> errors = {
      PoseErrors{0.2, 0.1, 0.05, 0.04},  // registered, in every accuracy bucket
      std::nullopt,                      // no pose
      PoseErrors{9.99, 7.0, 4.99, 6.0},  // registered, just
      PoseErrors{10.0, 8.0, 1.0, 1.0},   // RRE at the threshold: not registered
      PoseErrors{3.0, 2.0, 5.0, 5.5},    // RTE at the threshold: not registered
      PoseErrors{40.0, 30.0, 20.0, 25.0},
      std::nullopt,
  };
  const SplitSummary s = summarise_split("fake", errors);
  EXPECT_EQ(s.images, 7);
  EXPECT_EQ(s.failures, 2);
  EXPECT_DOUBLE_EQ(s.registration_recall,
                   2.0 / 7.0);  // failures count as not registered
  // Five poses: the medians are the third smallest values, the means over the
  // five.
  EXPECT_DOUBLE_EQ(s.rre_euler_deg.median, 9.99);
  EXPECT_DOUBLE_EQ(s.rre_geodesic_deg.median, 7.0);
  EXPECT_DOUBLE_EQ(s.rte_m.median, 4.99);
  EXPECT_DOUBLE_EQ(s.centre_error_m.median, 5.5);
  EXPECT_NEAR(s.rre_euler_deg.mean, (0.2 + 9.99 + 10.0 + 3.0 + 40.0) / 5, 1e-12);
  EXPECT_NEAR(s.rre_geodesic_deg.mean, (0.1 + 7.0 + 8.0 + 2.0 + 30.0) / 5, 1e-12);
  EXPECT_NEAR(s.rte_m.mean, (0.05 + 4.99 + 1.0 + 5.0 + 20.0) / 5, 1e-12);
  ASSERT_EQ(s.bucket_fraction.size(), 3u);
  EXPECT_DOUBLE_EQ(s.bucket_fraction[0], 1.0 / 7);  // 1 deg / 0.1 m
  EXPECT_DOUBLE_EQ(s.bucket_fraction[2],
                   1.0 / 7);  // 5 deg / 1 m: RTE 1.0 is not < 1

  const SplitSummary none = summarise_split("none", {std::nullopt, std::nullopt});
  EXPECT_EQ(none.failures, 2);
  EXPECT_EQ(none.registration_recall, 0.0);
  EXPECT_EQ(none.rte_m.median, 0.0);

  // The table: RR in percent with one decimal, medians and means with three.
  const std::string md = results_table_markdown({s, none});
  EXPECT_NE(md.find("| fake | 7 | 2 | 28.6 | 9.990 | 7.000 | 4.990 | 5.500 | "
                    "12.638 | 6.208 | 14.3 | 14.3 | 14.3 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| none | 2 | 2 | 0.0 |"), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(results_table_json({s}));
  EXPECT_DOUBLE_EQ(j["splits"][0]["rre_geodesic_deg"]["median"].get<double>(), 7.0);
  EXPECT_DOUBLE_EQ(j["splits"][0]["centre_error_m"]["mean"].get<double>(), s.centre_error_m.mean);
  EXPECT_EQ(j["splits"][0]["failures"].get<int>(), 2);
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

TEST(localize, EvalOfRealImagesMatchesItsPerImageResults) {
  const test::LocalizeFixture& f = test::localize_fixture();
  cpu::CpuBackend be(1);
  const auto net = model::load_model(be, f.trained_model);
  EvalOptions eo;
  eo.data = f.dataset;
  eo.split = "train";
  eo.every = 3;
  const EvalResult r = evaluate(*net, eo);
  ASSERT_GE(r.images.size(), 5u);
  std::vector<double> euler, geodesic, rte;
  int registered = 0, failed = 0, real_failures = 0, flagged = 0, flagged_failures = 0;
  double runtime = 0;
  for (const ImageResult& im : r.images) {
    runtime += im.times.total_ms;
    const bool failure = !im.errors || im.errors->rre_euler_deg > 10 || im.errors->rte_m > 5;
    real_failures += failure;
    flagged += im.verdict != "ok";
    flagged_failures += failure && im.verdict != "ok";
    if (!im.errors) {
      ++failed;
      continue;
    }
    euler.push_back(im.errors->rre_euler_deg);
    geodesic.push_back(im.errors->rre_geodesic_deg);
    rte.push_back(im.errors->rte_m);
    registered += im.errors->rre_euler_deg < 10 && im.errors->rte_m < 5;
  }
  ASSERT_FALSE(euler.empty()) << "no image got a pose";
  EXPECT_EQ(r.summary.images, int(r.images.size()));
  EXPECT_EQ(r.summary.failures, failed);
  EXPECT_DOUBLE_EQ(r.summary.registration_recall, double(registered) / double(r.images.size()));
  EXPECT_DOUBLE_EQ(r.summary.rre_euler_deg.median, median_of(euler));
  EXPECT_DOUBLE_EQ(r.summary.rre_geodesic_deg.median, median_of(geodesic));
  EXPECT_DOUBLE_EQ(r.summary.rte_m.median, median_of(rte));
  double mean = 0;
  for (double x : rte) mean += x / double(rte.size());
  EXPECT_NEAR(r.summary.rte_m.mean, mean, 1e-9);
  EXPECT_EQ(r.verdict.real_failures, real_failures);
  EXPECT_EQ(r.verdict.flagged, flagged);
  EXPECT_EQ(r.verdict.flagged_failures, flagged_failures);
  EXPECT_NEAR(r.mean_runtime_ms, runtime / double(r.images.size()), 1e-9);

  // The per-image CSV: a header and one row per image with the same numbers.
  const fs::path csv = fs::temp_directory_path() / ("trafficloc_eval_" + std::to_string(::getpid()) + ".csv");
  write_image_csv(csv.string(), r.images);
  std::ifstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const std::vector<std::string> header = split_csv(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return std::size_t(it - header.begin());
  };
  const std::size_t c_image = column("image"), c_ok = column("ok"), c_rte = column("rte_m"),
                    c_verdict = column("verdict"), c_inliers = column("inliers"), c_total = column("total_ms");
  for (const ImageResult& im : r.images) {
    ASSERT_TRUE(std::getline(in, line));
    const std::vector<std::string> row = split_csv(line);
    ASSERT_EQ(row.size(), header.size()) << line;
    EXPECT_EQ(std::stoi(row[c_image]), im.image);
    EXPECT_EQ(row[c_ok], im.errors ? "1" : "0");
    if (im.errors) {
      EXPECT_NEAR(std::stod(row[c_rte]), im.errors->rte_m, 1e-4 * (1 + im.errors->rte_m));
    }
    EXPECT_EQ(row[c_verdict], im.verdict);
    EXPECT_EQ(std::stoi(row[c_inliers]), im.inliers);
    EXPECT_NEAR(std::stod(row[c_total]), im.times.total_ms, 1e-3 * (1 + im.times.total_ms));
  }
  EXPECT_FALSE(std::getline(in, line)) << "more rows than images";
  fs::remove(csv);

  // Every image lands in the camera group of its record's height and pitch.
  int grouped = 0;
  for (const CameraGroup& g : camera_groups({r})) {
    grouped += g.summary.images;
    int expected = 0;
    for (const ImageResult& im : r.images)
      expected += std::abs(im.camera_height_m - g.height_m) < 0.005 && std::abs(im.camera_pitch_deg - g.pitch_deg) < 0.005;
    EXPECT_EQ(g.summary.images, expected) << g.height_m << " m, " << g.pitch_deg << " deg";
  }
  EXPECT_EQ(grouped, int(r.images.size()));
}

// --tiles gt: each image is matched against exactly the tiles its ground truth associates with
// it (the dataset's tiles[]), not the top-ranked ones.
TEST(localize, GroundTruthTilesAreTheImagesAssociatedTiles) {
  const test::LocalizeFixture& f = test::localize_fixture();
  cpu::CpuBackend be(1);
  const auto net = model::load_model(be, f.trained_model);
  EvalOptions eo;
  eo.data = f.dataset;
  eo.split = "train";
  eo.every = 5;
  eo.gt_tiles = true;
  const EvalResult r = evaluate(*net, eo);
  ASSERT_FALSE(r.images.empty());
  const io::Dataset data(f.dataset);
  const io::IntersectionRecord rec = data.intersection(f.intersection);
  const std::vector<Tile> tiles = localize::prepare_map(net->config, data.map(rec)).tiles;
  int compared = 0;
  for (const ImageResult& im : r.images) {
    std::vector<int> expected;
    for (const io::TileRecord& tr : rec.tiles)
      if (std::find(tr.images.begin(), tr.images.end(), im.image) != tr.images.end())
        expected.push_back(int(find_tile(tiles, tr.min_corner) - tiles.data()));
    std::vector<int> got = im.tiles;
    std::sort(expected.begin(), expected.end());
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expected) << "image " << im.image;
    compared += !expected.empty();
  }
  EXPECT_GT(compared, 0);
}

TEST(localize, CameraGroupsSplitTheResultsByHeightAndPitch) {
  auto image = [](double height, double pitch, std::optional<PoseErrors> e) {
    ImageResult im;
    im.camera_height_m = height;
    im.camera_pitch_deg = pitch;
    im.errors = e;
    return im;
  };
  EvalResult a;
  a.summary.split = "T1-T7";
  a.images = {image(6.5, 15, PoseErrors{1, 1, 0.5, 0.5}), image(7.5, 30, PoseErrors{20, 15, 1, 1}),
              image(6.5, 15, std::nullopt), image(6.5, 15.0000001, PoseErrors{2, 2, 1.5, 1.5}),
              image(7.5, 30, PoseErrors{3, 3, 4.0, 4.0})};
  EvalResult b;
  b.summary.split = "T10";
  b.images = {image(6.5, 20, PoseErrors{30, 30, 9, 9})};
  const std::vector<CameraGroup> g = camera_groups({a, b});
  ASSERT_EQ(g.size(), 3u);
  // T1-T7 at 6.5 m, 15 deg: 3 images, two registered, one without a pose, median RTE of (0.5, 1.5).
  EXPECT_EQ(g[0].summary.split, "T1-T7");
  EXPECT_DOUBLE_EQ(g[0].height_m, 6.5);
  EXPECT_DOUBLE_EQ(g[0].pitch_deg, 15);
  EXPECT_EQ(g[0].summary.images, 3);
  EXPECT_EQ(g[0].summary.failures, 1);
  EXPECT_DOUBLE_EQ(g[0].summary.registration_recall, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(g[0].summary.rte_m.median, 1.0);
  // 7.5 m, 30 deg: the 20 deg rotation error does not register.
  EXPECT_DOUBLE_EQ(g[1].height_m, 7.5);
  EXPECT_EQ(g[1].summary.images, 2);
  EXPECT_DOUBLE_EQ(g[1].summary.registration_recall, 0.5);
  EXPECT_DOUBLE_EQ(g[1].summary.rte_m.median, 2.5);
  EXPECT_EQ(g[2].summary.split, "T10");
  EXPECT_DOUBLE_EQ(g[2].summary.registration_recall, 0.0);
  const std::string md = camera_groups_markdown(g);
  EXPECT_NE(md.find("| T1-T7 | 6.50 | 15.0 | 3 | 66.7 | 1 | 1.50 | 1.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| T10 | 6.50 | 20.0 | 1 | 0.0 | 0 | 30.00 | 9.00 |"), std::string::npos) << md;
}

}  // namespace
}  // namespace trafficloc::localize
