// eval compare: the paired comparison of two evaluations, on hand-made cases whose answers are
// known, and the images CSV read back as eval writes it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "test_files.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/localize/eval_comparison.hpp"
#include "trafficloc/localize/evaluation.hpp"

namespace trafficloc::localize {
namespace {

namespace fs = std::filesystem;

ImageErrorRow row(const std::string& inter, int image, std::optional<double> rre, double rte = 1.0) {
  ImageErrorRow r{inter, image, std::nullopt};
  if (rre) r.errors = PoseErrors{*rre, 0.7 * *rre, rte, rte};
  return r;
}

using test::expect_error;
using test::temp_file;

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(EvalComparison, IdenticalRunsChangeNothing) {
  std::vector<ImageErrorRow> a;
  for (int i = 0; i < 40; ++i) a.push_back(row("x", i, i % 7 ? std::optional<double>(0.5 * i) : std::nullopt, 0.1 * i));
  const EvalComparison c = compare_evaluations(a, a);
  EXPECT_EQ(c.images, 40);
  EXPECT_EQ(c.recall_a, c.recall_b);
  EXPECT_EQ(c.registered_only_a + c.registered_only_b, 0);
  EXPECT_EQ(c.rre.change, 0);
  EXPECT_EQ(c.rre.low, 0);
  EXPECT_EQ(c.rre.high, 0);
  EXPECT_EQ(c.rte.change, 0);
  EXPECT_EQ(c.unchanged, c.with_pose_in_both);
  EXPECT_EQ(c.with_pose_in_both, 40 - 6);  // i = 0, 7, ..., 35 have no pose
}

TEST(EvalComparison, AShiftOfEveryImageIsTheChangeWithNoSpread) {
  // B = A + 0.5 deg, + 0.2 m on every image: every resample's medians differ by exactly that.
  std::vector<ImageErrorRow> a, b;
  for (int i = 0; i < 25; ++i) {
    a.push_back(row("x", i, 1.0 + i, 0.3 * i));
    b.push_back(row("x", i, 1.5 + i, 0.3 * i + 0.2));
  }
  const EvalComparison c = compare_evaluations(a, b);
  EXPECT_DOUBLE_EQ(c.rre.a, 13.0);  // the median of 1..25
  EXPECT_DOUBLE_EQ(c.rre.b, 13.5);
  EXPECT_NEAR(c.rre.change, 0.5, 1e-12);
  EXPECT_NEAR(c.rre.low, 0.5, 1e-12);
  EXPECT_NEAR(c.rre.high, 0.5, 1e-12);
  EXPECT_NEAR(c.rte.change, 0.2, 1e-12);
  EXPECT_NEAR(c.rre_per_image.signed_median, 0.5, 1e-12);
  EXPECT_NEAR(c.rre_per_image.size_median, 0.5, 1e-12);
  EXPECT_EQ(c.worse, 25);
  EXPECT_EQ(c.better, 0);
}

TEST(EvalComparison, RegistrationsPairsAndMediansOverThePosesOfEachRun) {
  // Image 0: registered by A only (B has no pose); image 1: B only (A's RTE is 6 m); image 9
  // is only in A and image 10 only in B: both are left out.
  std::vector<ImageErrorRow> a{row("x", 0, 2.0), row("x", 1, 3.0, 6.0), row("x", 2, 4.0), row("x", 9, 1.0)};
  std::vector<ImageErrorRow> b{row("x", 2, 3.0), row("x", 1, 2.0), row("x", 0, std::nullopt), row("x", 10, 1.0)};
  const EvalComparison c = compare_evaluations(a, b);
  EXPECT_EQ(c.images, 3);
  EXPECT_EQ(c.only_in_a, 1);
  EXPECT_EQ(c.only_in_b, 1);
  EXPECT_EQ(c.registered_only_a, 1);
  EXPECT_EQ(c.registered_only_b, 1);
  EXPECT_NEAR(c.recall_a, 2.0 / 3, 1e-12);
  EXPECT_NEAR(c.recall_b, 2.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(c.rre.a, 3.0);  // of 2, 3, 4
  EXPECT_DOUBLE_EQ(c.rre.b, 2.5);  // of 3, 2: image 0 has no pose in B
  EXPECT_EQ(c.with_pose_in_both, 2);
  EXPECT_EQ(c.better, 2);  // images 1 and 2 both lost 1 deg
  EXPECT_NEAR(c.rre_per_image.signed_median, -1.0, 1e-12);
  EXPECT_THROW(compare_evaluations({row("x", 0, 1.0)}, {row("y", 0, 1.0)}), Error);
}

TEST(EvalComparison, TheIntervalHoldsTheChangeAndNarrowsWithMoreImages) {
  // Random errors, B = A plus noise of zero median: the interval brackets the change and is
  // about sqrt(16) = 4 times narrower with 16 times the images.
  auto width = [](int n) {
    std::mt19937 rng(7);
    std::exponential_distribution<double> err(0.4);
    std::normal_distribution<double> noise(0.0, 0.5);
    std::vector<ImageErrorRow> a, b;
    for (int i = 0; i < n; ++i) {
      const double e = err(rng);
      a.push_back(row("x", i, e));
      b.push_back(row("x", i, std::abs(e + noise(rng))));
    }
    const EvalComparison c = compare_evaluations(a, b, {.bootstrap_samples = 1000});
    EXPECT_LE(c.rre.low, c.rre.change);
    EXPECT_GE(c.rre.high, c.rre.change);
    EXPECT_EQ(compare_evaluations(a, b, {.bootstrap_samples = 1000}).rre.low, c.rre.low);  // seeded
    return c.rre.high - c.rre.low;
  };
  const double narrow = width(3200), wide = width(200);
  EXPECT_GT(wide / narrow, 2.5);
  EXPECT_LT(wide / narrow, 6.5);
}

TEST(EvalComparison, ReadsTheImagesCsvEvalWrites) {
  std::vector<ImageResult> images(3);
  images[0].intersection = "city_01";
  images[0].image = 4;
  images[0].errors = PoseErrors{1.25, 0.75, 0.5, 0.45};
  images[0].verdict = "ok";
  images[1].intersection = "city_01";
  images[1].image = 12;
  images[1].verdict = "failed";
  images[2].intersection = "village_01";
  images[2].image = 4;
  images[2].errors = PoseErrors{12.5, 9.0, 6.25, 6.0};
  images[2].verdict = "uncertain";
  const fs::path path = temp_file("images_val.csv");
  write_image_csv(path.string(), images);
  const std::vector<ImageErrorRow> rows = read_image_errors_csv(path.string());
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].intersection, "city_01");
  EXPECT_EQ(rows[0].image, 4);
  ASSERT_TRUE(rows[0].errors);
  EXPECT_DOUBLE_EQ(rows[0].errors->rre_euler_deg, 1.25);
  EXPECT_DOUBLE_EQ(rows[0].errors->rte_m, 0.5);
  EXPECT_FALSE(rows[1].errors);
  EXPECT_EQ(rows[2].intersection, "village_01");
  EXPECT_DOUBLE_EQ(rows[2].errors->centre_error_m, 6.0);
}

TEST(EvalComparison, BadCsvFilesNameTheFileAndLine) {
  auto message = [](const std::string& text) {
    const fs::path path = temp_file("bad.csv");
    write_text(path, text);
    return expect_error([&] { read_image_errors_csv(path.string()); });
  };
  const std::string header = "intersection,image,ok,rre_euler_deg,rre_geodesic_deg,rte_m,centre_error_m\n";
  EXPECT_NE(message("").find("empty file"), std::string::npos);
  EXPECT_NE(message("intersection,image\n").find("no column 'ok'"), std::string::npos);
  EXPECT_NE(message(header + "x,1,1,2.0,1.0\n").find("bad.csv:2: 5 fields"), std::string::npos);
  EXPECT_NE(message(header + "x,1,1,2.0,1.0,0.5,0.4\nx,2,1,abc,1,1,1\n").find("bad.csv:3: 'abc'"), std::string::npos);
  EXPECT_NE(message(header + "x,1,1,nan,1,1,1\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(message(header + "x,1,2,1,1,1,1\n").find("column 'ok' is '2'"), std::string::npos);
  EXPECT_NE(message(header + "x,1,0,,,,\nx,1,0,,,,\n").find("listed twice"), std::string::npos);
  EXPECT_THROW(read_image_errors_csv(temp_file("none.csv").string()), Error);
}

}  // namespace
}  // namespace trafficloc::localize
