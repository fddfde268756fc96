// The localization path never reads ground truth: a copy of the dataset in
// which every image's pose is replaced by an unrelated one and every tile's
// image associations (which the generator derives from the poses) are removed
// gives the same tile ranking, the same matches and the same pose, bit for bit,
// both through localize() and through eval (whose errors do change).
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <random>

#include "localize_fixture.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/localize/evaluation.hpp"
#include "trafficloc/model/model_loading.hpp"

namespace trafficloc::localize {
namespace {

namespace fs = std::filesystem;

// A copy of `dataset` whose images have random poses (consistent position,
// heights and angles made up too) and whose tile records name no images.
fs::path without_ground_truth(const std::string& dataset, const std::string& intersection) {
  const fs::path copy = fs::temp_directory_path() / ("trafficloc_no_gt_" + std::to_string(::getpid()));
  fs::remove_all(copy);
  fs::copy(dataset, copy, fs::copy_options::recursive);
  const fs::path file = copy / intersection / "intersection.json";
  io::IntersectionRecord rec = io::read_intersection_record(file.string());
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1, 1);
  for (io::ImageRecord& im : rec.images) {
    Pose P;
    P.R = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    P.t = Eigen::Vector3d(40 * u(rng), 40 * u(rng), 10 * u(rng));
    im.T_cam_world = P;
    im.position = P.centre();
    im.height = 100, im.yaw_deg = 1, im.pitch_deg = 2;
  }
  for (io::TileRecord& t : rec.tiles) t.images.clear(), t.fractions.clear();
  io::write_intersection_record(file.string(), rec);
  return copy;
}

TEST(localize, TileRankingAndPoseReadNoGroundTruth) {
  const test::LocalizeFixture& f = test::localize_fixture();
  const fs::path copy = without_ground_truth(f.dataset, f.intersection);
  cpu::CpuBackend be(1);
  const auto net = model::load_model(be, f.trained_model);

  const io::Dataset original(f.dataset), blind(copy.string());
  const io::IntersectionRecord rec_o = original.intersection(f.intersection),
                               rec_b = blind.intersection(f.intersection);
  ASSERT_EQ(rec_o.images.size(), rec_b.images.size());
  const std::size_t i = std::size_t(f.image);
  ASSERT_GT((rec_o.images[i].position - rec_b.images[i].position).norm(), 1.0) << "the copy's poses were not replaced";
  const PreparedMap map_o = prepare_map(net->config, original.map(rec_o)),
                    map_b = prepare_map(net->config, blind.map(rec_b));
  const Localization a = localize(*net, original.image(rec_o, i), rec_o.images[i].K, map_o);
  const Localization b = localize(*net, blind.image(rec_b, i), rec_b.images[i].K, map_b);
  // The comparison is about a real pose: the trained model localizes this
  // image.
  ASSERT_TRUE(a.ok) << a.pose.reason;
  ASSERT_EQ(a.tiles.size(), b.tiles.size());
  for (std::size_t k = 0; k < a.tiles.size(); ++k) {
    EXPECT_EQ(a.tiles[k].tile, b.tiles[k].tile) << "rank " << k;
    EXPECT_EQ(a.tiles[k].score, b.tiles[k].score) << "rank " << k;
    EXPECT_EQ(a.tiles[k].groups, b.tiles[k].groups) << "rank " << k;
    EXPECT_EQ(a.tiles[k].inliers, b.tiles[k].inliers) << "rank " << k;
  }
  ASSERT_EQ(a.matches_all.pixels.size(), b.matches_all.pixels.size());
  for (std::size_t k = 0; k < a.matches_all.pixels.size(); ++k) {
    EXPECT_EQ(a.matches_all.pixels[k], b.matches_all.pixels[k]);
    EXPECT_EQ(a.matches_all.points[k], b.matches_all.points[k]);
  }
  EXPECT_EQ(a.inlier, b.inlier);
  EXPECT_EQ(a.pose.T_cam_world.matrix(), b.pose.T_cam_world.matrix());
  EXPECT_EQ(a.verdict, b.verdict);

  // Through eval: the same localizations image by image (with the ground-truth
  // focal, which is an input), different errors against the replaced poses.
  EvalOptions eo;
  eo.split = "train";
  eo.every = 4;
  eo.data = f.dataset;
  const EvalResult ea = evaluate(*net, eo);
  eo.data = copy.string();
  const EvalResult eb = evaluate(*net, eo);
  ASSERT_EQ(ea.images.size(), eb.images.size());
  ASSERT_GE(ea.images.size(), 3u);
  int errors_differ = 0;
  for (std::size_t k = 0; k < ea.images.size(); ++k) {
    const ImageResult &x = ea.images[k], &y = eb.images[k];
    EXPECT_EQ(x.image, y.image);
    EXPECT_EQ(x.tiles, y.tiles) << "image " << x.image;
    EXPECT_EQ(x.inliers, y.inliers) << "image " << x.image;
    EXPECT_EQ(x.matches, y.matches) << "image " << x.image;
    EXPECT_EQ(x.verdict, y.verdict) << "image " << x.image;
    EXPECT_EQ(x.focal, y.focal) << "image " << x.image;
    ASSERT_EQ(x.errors.has_value(), y.errors.has_value());
    if (x.errors) errors_differ += std::abs(x.errors->rte_m - y.errors->rte_m) > 1.0;
  }
  EXPECT_GT(errors_differ, 0) << "eval did not see the replaced poses";
  fs::remove_all(copy);
}

}  // namespace
}  // namespace trafficloc::localize
