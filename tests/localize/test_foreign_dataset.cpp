// A dataset written the way another tool would write one, from scratch: maps with only x y z
// (a binary PLY of doubles, an ascii PCD), PNG images, intersection.json and dataset.json with
// only the required fields, its own intersection and split names, no depth, no tiles. It must
// load, its splits must give the right images, eval must run on it end to end, and training
// must refuse it with a clear message. Then generated images rewritten that way must localize
// exactly as the originals do.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "localize_fixture.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/localize/evaluation.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/model/trafficloc_net.hpp"
#include "trafficloc/train/trainer.hpp"

namespace trafficloc::localize {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kWidth = 160, kHeight = 90;

// A street: a 41 x 41 m ground grid and a 12 m facade along y = 15 (2,214 points, one tile).
std::vector<Eigen::Vector3d> street_points() {
  std::vector<Eigen::Vector3d> p;
  for (int x = -20; x <= 20; ++x)
    for (int y = -20; y <= 20; ++y) p.emplace_back(x, y, 0.0);
  for (int x = -20; x <= 20; ++x)
    for (int z = 0; z <= 12; ++z) p.emplace_back(x, 15.0, z + 0.5);
  return p;
}

void write_ply_doubles(const fs::path& path, const std::vector<Eigen::Vector3d>& points) {
  std::ofstream f(path, std::ios::binary);
  f << "ply\nformat binary_little_endian 1.0\nelement vertex " << points.size()
    << "\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
  for (const Eigen::Vector3d& q : points) f.write(reinterpret_cast<const char*>(q.data()), 3 * sizeof(double));
}

void write_ascii_pcd(const fs::path& path, const std::vector<Eigen::Vector3d>& points) {
  std::ofstream f(path);
  f << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
    << "WIDTH " << points.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points.size() << "\nDATA ascii\n";
  for (const Eigen::Vector3d& q : points) f << q.x() << ' ' << q.y() << ' ' << q.z() << '\n';
}

// T_cam_world (4 x 4 rows) of a camera at `centre` looking along yaw, pitched down, no roll.
json pose_rows(const Eigen::Vector3d& centre, double yaw_deg, double pitch_deg) {
  const double y = yaw_deg * M_PI / 180, p = pitch_deg * M_PI / 180;
  const Eigen::Vector3d forward(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), -std::sin(p));
  const Eigen::Vector3d right(std::sin(y), -std::cos(y), 0.0);
  Eigen::Matrix3d R;
  R.row(0) = right.transpose();
  R.row(1) = forward.cross(right).transpose();
  R.row(2) = forward.transpose();
  const Eigen::Vector3d t = -R * centre;
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({R(r, 0), R(r, 1), R(r, 2), t(r)});
  rows.push_back({0, 0, 0, 1});
  return rows;
}

// One camera image (a gradient that differs per image) and its minimal record.
json write_image(const fs::path& folder, const std::string& file, const std::string& split, int seed,
                 const Eigen::Vector3d& centre, double yaw_deg) {
  RgbImage im(kWidth, kHeight);
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      std::uint8_t* px = im.at(u, v);
      px[0] = std::uint8_t((u * 3 + seed * 40) % 256), px[1] = std::uint8_t((v * 5 + seed * 17) % 256);
      px[2] = std::uint8_t(((u / 8 + v / 8) % 2) * 200);
    }
  fs::create_directories((folder / file).parent_path());
  write_png((folder / file).string(), im);
  const Intrinsics K = Intrinsics::from_hfov(kWidth, kHeight, M_PI / 2);
  return {{"image", file},
          {"split", split},
          {"intrinsics",
           {{"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}, {"width", K.width}, {"height", K.height}}},
          {"T_cam_world", pose_rows(centre, yaw_deg, 15)}};
}

void write_record(const fs::path& folder, const std::string& name, const std::string& map, const json& images) {
  std::ofstream(folder / "intersection.json")
      << json{{"format_version", 1}, {"name", name}, {"map", {{"file", map}}}, {"images", images}}.dump(1);
}

// harbour_cam (PLY map): images of the splits harbour (0, 2, 4) and train (1, 3); depot_cam
// (PCD map): two images of the split depot_night. `splits` is dataset.json's split map.
fs::path foreign_dataset(const std::string& tag, const json& splits) {
  const fs::path root = fs::temp_directory_path() / ("trafficloc_foreign_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const std::vector<Eigen::Vector3d> points = street_points();
  const fs::path harbour = root / "harbour_cam", depot = root / "depot_cam";
  fs::create_directories(harbour);
  fs::create_directories(depot);
  write_ply_doubles(harbour / "cloud.ply", points);
  json images = json::array();
  const char* split[] = {"harbour", "train", "harbour", "train", "harbour"};
  for (int i = 0; i < 5; ++i)
    images.push_back(write_image(harbour, "frames/f" + std::to_string(i) + ".png", split[i], i,
                                 {-8.0 + 4 * i, -5.0, 6.0}, 80 + 5 * i));
  write_record(harbour, "harbour_cam", "cloud.ply", images);
  write_ascii_pcd(depot / "lidar.pcd", points);
  images = json::array();
  for (int i = 0; i < 2; ++i)
    images.push_back(
        write_image(depot, "night_" + std::to_string(i) + ".png", "depot_night", 10 + i, {6.0 * i, 0.0, 7.0}, 95));
  write_record(depot, "depot_cam", "lidar.pcd", images);
  std::ofstream(root / "dataset.json") << json{
      {"format_version", 1},
      {"intersections", json::array({{{"name", "harbour_cam"}}, {{"name", "depot_cam"}}})},
      {"splits", splits}}.dump(1);
  return root;
}

json default_splits() {
  return json::parse(R"({"harbour": ["harbour_cam"], "train": ["harbour_cam"], "depot_night": ["depot_cam"]})");
}

using SplitImages = std::vector<std::pair<std::string, std::vector<std::size_t>>>;

TEST(localize, ForeignDatasetLoads) {
  const fs::path root = foreign_dataset("load", default_splits());
  const io::Dataset ds(root.string());
  ASSERT_EQ(ds.index().intersections.size(), 2u);
  const io::IntersectionRecord h = ds.intersection("harbour_cam"), d = ds.intersection("depot_cam");
  ASSERT_EQ(h.images.size(), 5u);
  ASSERT_EQ(d.images.size(), 2u);
  EXPECT_TRUE(h.tiles.empty());
  const std::size_t n = street_points().size();
  const PointCloud ply = ds.map(h), pcd = ds.map(d);
  EXPECT_EQ(ply.size(), n);
  EXPECT_EQ(pcd.size(), n);
  EXPECT_FALSE(ply.has_intensity());
  EXPECT_FALSE(pcd.has_intensity());
  const RgbImage im = ds.image(h, 2);
  EXPECT_EQ(im.width, kWidth);
  EXPECT_EQ(im.height, kHeight);
  // No depth: asking for it is a clear error, not a failed file read.
  try {
    ds.depth(h, 0);
    FAIL() << "expected an error for the missing depth";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no depth"), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}

TEST(localize, ForeignSplitNamesGiveTheirImages) {
  const fs::path root = foreign_dataset("splits", default_splits());
  const std::string data = root.string();
  EXPECT_EQ(split_images(data, "harbour", 1), (SplitImages{{"harbour_cam", {0, 2, 4}}}));
  EXPECT_EQ(split_images(data, "harbour", 2), (SplitImages{{"harbour_cam", {0, 4}}}));
  EXPECT_EQ(split_images(data, "depot_night", 1), (SplitImages{{"depot_cam", {0, 1}}}));
  EXPECT_EQ(split_images(data, "train", 1), (SplitImages{{"harbour_cam", {1, 3}}}));
  // val: train images whose capture group (by default their index in the split) is a multiple of 8.
  EXPECT_EQ(split_images(data, "val", 1), (SplitImages{{"harbour_cam", {1}}}));
  EXPECT_EQ(evaluation_splits_of(data, "all"), (std::vector<std::string>{"depot_night", "harbour"}));
  EXPECT_EQ(evaluation_splits_of(data, "harbour"), std::vector<std::string>{"harbour"});
  EXPECT_EQ(evaluation_splits_of(data, "val"), std::vector<std::string>{"val"});
  fs::remove_all(root);
}

TEST(localize, EvaluationSplitsOfAGeneratedIndex) {
  // The generator's index lists train, T1-T7, T1-T7_hard and T10: "all" is the three test splits in that order.
  const fs::path root = fs::temp_directory_path() / ("trafficloc_foreign_generated_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  io::DatasetIndex idx;
  idx.splits["train"] = {"old_town_02"};
  idx.splits["T10"] = {"downtown_01"};
  idx.splits["T1-T7_hard"] = {"old_town_01"};
  idx.splits["T1-T7"] = {"old_town_01"};
  io::write_dataset_index((root / "dataset.json").string(), idx);
  EXPECT_EQ(evaluation_splits_of(root.string(), "all"), (std::vector<std::string>{"T1-T7", "T1-T7_hard", "T10"}));
  idx.splits = {{"train", {"old_town_02"}}};
  io::write_dataset_index((root / "dataset.json").string(), idx);
  EXPECT_THROW(evaluation_splits_of(root.string(), "all"), Error);
  fs::remove_all(root);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(localize, SplitWithoutImagesIsNamed) {
  json splits = default_splits();
  splits["harbour_night"] = {"harbour_cam"};
  const fs::path root = foreign_dataset("empty", splits);
  const std::string data = root.string();
  const std::string m = error_of([&] { split_images(data, "harbour_night", 1); });
  EXPECT_NE(m.find("split 'harbour_night'"), std::string::npos) << m;
  EXPECT_NE(m.find("has no images"), std::string::npos) << m;
  EXPECT_NE(m.find("harbour, train"), std::string::npos) << m;  // the split values that exist
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  const std::string u = error_of([&] { split_images(data, "harbor", 1); });
  EXPECT_NE(u.find("no split 'harbor'"), std::string::npos) << u;
  fs::remove_all(root);
}

// A split naming an intersection whose folder is missing is an error, not a smaller table;
// allow_missing evaluates the rest and says which are missing.
TEST(localize, SplitWithAMissingIntersectionIsAnError) {
  json splits = default_splits();
  splits["harbour"] = {"harbour_cam", "quay_cam"};  // quay_cam has no folder
  const fs::path root = foreign_dataset("missing", splits);
  const std::string data = root.string();
  const std::string m = error_of([&] { split_images(data, "harbour", 1); });
  EXPECT_NE(m.find("1 of the 2 intersections of split 'harbour' are missing"), std::string::npos) << m;
  EXPECT_NE(m.find("quay_cam"), std::string::npos) << m;
  EXPECT_NE(m.find("--allow-missing"), std::string::npos) << m;
  std::vector<std::string> missing;
  EXPECT_EQ(split_images(data, "harbour", 1, 8, true, &missing), (SplitImages{{"harbour_cam", {0, 2, 4}}}));
  EXPECT_EQ(missing, std::vector<std::string>{"quay_cam"});
  fs::remove_all(root);
}

TEST(localize, EvaluateRunsOnAForeignDataset) {
  const fs::path root = foreign_dataset("eval", default_splits());
  cpu::CpuBackend be(1);
  const model::TrafficLocNet net(nn::Scope::root(be, 1), test::tiny_config());  // untrained: it runs, poses or not
  const io::Dataset ds(root.string());
  for (const auto& [split, name, images] : std::vector<std::tuple<std::string, std::string, std::vector<int>>>{
           {"harbour", "harbour_cam", {0, 2, 4}}, {"depot_night", "depot_cam", {0, 1}}}) {
    EvalOptions o;
    o.data = root.string();
    o.split = split;
    const EvalResult r = evaluate(net, o);
    EXPECT_EQ(r.summary.split, split);
    EXPECT_EQ(r.summary.images, int(images.size())) << split;
    ASSERT_EQ(r.images.size(), images.size()) << split;
    const io::IntersectionRecord rec = ds.intersection(name);
    for (std::size_t k = 0; k < images.size(); ++k) {
      EXPECT_EQ(r.images[k].intersection, name);
      EXPECT_EQ(r.images[k].image, images[k]);
      EXPECT_EQ(r.images[k].focal_gt, rec.images[std::size_t(images[k])].K.fx);
      EXPECT_FALSE(r.images[k].verdict.empty());
    }
  }
  fs::remove_all(root);
}

TEST(localize, ConvertedGeneratedImagesLocalizeAsTheOriginals) {
  // Three train images of the fixture's generated intersection, rewritten as another tool would
  // (an x y z PLY map, minimal records, its own names): the trained model must give the same
  // result for each as on the original dataset.
  const test::LocalizeFixture& f = test::localize_fixture();
  const io::Dataset original(f.dataset);
  const io::IntersectionRecord rec = original.intersection(f.intersection);
  const std::vector<std::size_t> train = io::images_of_split(rec, "train");
  std::vector<std::size_t> chosen = {std::size_t(f.image)};
  for (std::size_t i : train)
    if (chosen.size() < 3 && i != chosen[0]) chosen.push_back(i);
  ASSERT_EQ(chosen.size(), 3u);

  const fs::path root = fs::temp_directory_path() / ("trafficloc_foreign_converted_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "harbour_cam" / "shots");
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3f& q : original.map(rec).xyz) points.push_back(q.cast<double>());  // exact
  write_ply_doubles(root / "harbour_cam" / "map.ply", points);
  json images = json::array();
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    const io::ImageRecord& ir = rec.images[chosen[k]];
    const std::string file = "shots/" + std::to_string(k) + ".png";
    fs::copy_file(fs::path(original.folder(f.intersection)) / ir.image, root / "harbour_cam" / file);
    const Eigen::Matrix4d m = ir.T_cam_world.matrix();
    json rows = json::array();
    for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
    images.push_back({{"image", file},
                      {"split", "harbour"},
                      {"intrinsics",
                       {{"fx", ir.K.fx},
                        {"fy", ir.K.fy},
                        {"cx", ir.K.cx},
                        {"cy", ir.K.cy},
                        {"width", ir.K.width},
                        {"height", ir.K.height}}},
                      {"T_cam_world", rows}});
  }
  write_record(root / "harbour_cam", "harbour_cam", "map.ply", images);
  std::ofstream(root / "dataset.json") << json::parse(
                                              R"({"format_version": 1, "intersections": [{"name": "harbour_cam"}],
      "splits": {"harbour": ["harbour_cam"]}})")
                                              .dump(1);

  cpu::CpuBackend be(1);
  const auto net = model::load_model(be, f.trained_model);
  EvalOptions o;
  o.data = root.string();
  o.split = "harbour";
  const EvalResult r = evaluate(*net, o);
  ASSERT_EQ(r.images.size(), 3u);
  EXPECT_EQ(r.summary.images, 3);
  const PreparedMap prepared = prepare_map(net->config, original.map(rec));
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    const io::ImageRecord& ir = rec.images[chosen[k]];
    const Localization loc = localize(*net, original.image(rec, chosen[k]), ir.K, prepared);
    const ImageResult& got = r.images[k];
    EXPECT_EQ(got.image, int(k));
    EXPECT_EQ(got.verdict, loc.verdict) << k;
    EXPECT_EQ(got.inliers, int(loc.pose.inlier_count())) << k;
    ASSERT_EQ(got.errors.has_value(), loc.ok) << k;
    if (loc.ok) {
      const PoseErrors e = pose_errors(ir.T_cam_world, loc.pose.T_cam_world);
      EXPECT_EQ(got.errors->rre_geodesic_deg, e.rre_geodesic_deg) << k;
      EXPECT_EQ(got.errors->rte_m, e.rte_m) << k;
    }
  }
  // The image the model was trained on is localized.
  ASSERT_TRUE(r.images[0].errors.has_value());
  EXPECT_LT(r.images[0].errors->rte_m, 1.0);
  fs::remove_all(root);
}

TEST(localize, TrainingRefusesADatasetWithoutTiles) {
  const fs::path root = foreign_dataset("train", default_splits());
  train::TrainOptions o;
  o.data = root.string();
  o.out = (root / "run").string();
  o.model = test::tiny_config();
  o.quiet = true;
  cpu::CpuBackend be(1);
  const std::string m = error_of([&] { train::train(o, be); });
  EXPECT_NE(m.find("tiles"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(o.out));  // refused before anything is written
  fs::remove_all(root);
}

}  // namespace
}  // namespace trafficloc::localize
