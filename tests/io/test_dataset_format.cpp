#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "trafficloc/core/error.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/io/dataset_format.hpp"

namespace fs = std::filesystem;
using namespace trafficloc;
using namespace trafficloc::io;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("trafficloc_fmt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

IntersectionRecord sample_record() {
  IntersectionRecord r;
  r.name = "city_02";
  r.style = "city";
  r.role = "train";
  r.seed = 0xfedcba9876543210ull;
  r.map_points = 1234;
  r.crop_min = {-50, -50, -5};
  r.crop_max = {50, 50, 45};
  r.lidar_rays = 99, r.lidar_returns = 77, r.lidar_drive_m = 321.5;
  for (int i = 0; i < 3; ++i) {
    ImageRecord im;
    im.image = "images/train_000" + std::to_string(i) + ".png";
    im.depth = "depth/train_000" + std::to_string(i) + ".png";
    im.split = "train";
    im.index = i;
    im.capture_group = i / 2;
    im.K = Intrinsics::from_hfov(512, 288, M_PI / 2);
    im.T_cam_world.R = Eigen::AngleAxisd(0.3 * i + 0.1, Eigen::Vector3d(0.2, -0.5, 1).normalized()).toRotationMatrix();
    im.T_cam_world.t = Eigen::Vector3d(1.0 / 3.0, -2.5 * i, 7.125);
    im.position = im.T_cam_world.centre();
    im.height = 7, im.yaw_deg = 45.0 * i, im.pitch_deg = 15;
    r.images.push_back(im);
  }
  TileRecord t;
  t.index = 0, t.min_corner = {-50, -50, 0}, t.size = 50, t.points = 1000, t.images = {0, 2}, t.fractions = {0.5, 0.75};
  r.tiles.push_back(t);
  return r;
}

}  // namespace

TEST(DatasetFormat, IntersectionRecordRoundTripsExactly) {
  const fs::path dir = temp_dir("rec");
  const IntersectionRecord r = sample_record();
  write_intersection_record((dir / "intersection.json").string(), r);
  const IntersectionRecord b = read_intersection_record((dir / "intersection.json").string());
  EXPECT_EQ(b.name, r.name);
  EXPECT_EQ(b.seed, r.seed);  // 64-bit seeds survive JSON
  EXPECT_EQ(b.map_points, r.map_points);
  EXPECT_EQ(b.lidar_drive_m, r.lidar_drive_m);
  ASSERT_EQ(b.images.size(), r.images.size());
  for (std::size_t i = 0; i < r.images.size(); ++i) {
    EXPECT_EQ(b.images[i].image, r.images[i].image);
    EXPECT_EQ(b.images[i].capture_group, r.images[i].capture_group);
    EXPECT_EQ(b.images[i].K.fx, r.images[i].K.fx);
    EXPECT_EQ(b.images[i].K.cy, r.images[i].K.cy);
    EXPECT_EQ((b.images[i].T_cam_world.matrix() - r.images[i].T_cam_world.matrix()).norm(), 0.0);
    EXPECT_EQ(b.images[i].yaw_deg, r.images[i].yaw_deg);
  }
  ASSERT_EQ(b.tiles.size(), 1u);
  EXPECT_EQ(b.tiles[0].images, r.tiles[0].images);
  EXPECT_EQ(b.tiles[0].fractions, r.tiles[0].fractions);
  fs::remove_all(dir);
}

TEST(DatasetFormat, DatasetIndexRoundTripsAndOpens) {
  const fs::path dir = temp_dir("index");
  DatasetIndex idx;
  idx.generator_version = "9.9";
  idx.preset = "small";
  idx.seed = 42;
  idx.styles = {{"city", true}, {"downtown", false}};
  idx.intersections = {{"city_01", "city", "test", {"test", "test_hard"}, 576}};
  idx.splits["T1-T7"] = {"city_01"};
  idx.settings_json = R"({"a":1})";
  write_dataset_index((dir / "dataset.json").string(), idx);
  const Dataset ds(dir.string());
  EXPECT_EQ(ds.index().seed, 42u);
  EXPECT_EQ(ds.index().styles, idx.styles);
  ASSERT_EQ(ds.index().intersections.size(), 1u);
  EXPECT_EQ(ds.index().intersections[0].splits, (std::vector<std::string>{"test", "test_hard"}));
  EXPECT_EQ(ds.index().splits.at("T1-T7"), std::vector<std::string>{"city_01"});
  EXPECT_EQ(ds.index().settings_json, R"({"a":1})");
  // The intersection folder is not there yet.
  EXPECT_THROW(ds.intersection("city_01"), Error);
  fs::remove_all(dir);
}

TEST(DatasetFormat, MalformedFilesGiveClearErrors) {
  const fs::path dir = temp_dir("bad");
  EXPECT_THROW(Dataset(dir.string()), Error);  // no dataset.json
  { std::ofstream(dir / "dataset.json") << "{ not json"; }
  EXPECT_THROW(read_dataset_index((dir / "dataset.json").string()), Error);
  { std::ofstream(dir / "dataset.json") << R"({"format_version": 99})"; }
  try {
    read_dataset_index((dir / "dataset.json").string());
    FAIL() << "expected a version error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("version 99"), std::string::npos) << e.what();
  }
  // A record whose pose is not a rotation, and one whose tile lists a missing image.
  IntersectionRecord r = sample_record();
  write_intersection_record((dir / "i.json").string(), r);
  std::ifstream in(dir / "i.json");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  IntersectionRecord bad = r;
  bad.images[0].T_cam_world.R(0, 0) = 2.0;
  write_intersection_record((dir / "j.json").string(), bad);
  EXPECT_THROW(read_intersection_record((dir / "j.json").string()), Error);
  bad = r;
  bad.tiles[0].images = {0, 7};
  write_intersection_record((dir / "k.json").string(), bad);
  EXPECT_THROW(read_intersection_record((dir / "k.json").string()), Error);
  bad = r;
  bad.images[1].K.fx = 0;
  write_intersection_record((dir / "l.json").string(), bad);
  EXPECT_THROW(read_intersection_record((dir / "l.json").string()), Error);
  fs::remove_all(dir);
}

namespace {

// Writes the sample record, lets `edit` change image 1 of its JSON, and reads it back: the
// loader's error message, or "" when it loads.
std::string load_edited(const std::string& name, const std::function<void(nlohmann::json&)>& edit) {
  const fs::path dir = temp_dir(name);
  const std::string path = (dir / "intersection.json").string();
  write_intersection_record(path, sample_record());
  nlohmann::json j;
  std::ifstream(path) >> j;
  edit(j["images"][1]);
  std::ofstream(path) << j.dump(1);
  std::string message;
  try {
    read_intersection_record(path);
  } catch (const Error& e) {
    message = e.what();
  }
  fs::remove_all(dir);
  return message;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(DatasetFormat, TransposedPoseIsRefused) {
  // Column-major T_cam_world: the rotation block stays a rotation (R^T), so only the last row
  // and the recorded position can tell.
  const std::string m = load_edited("transposed", [](nlohmann::json& im) {
    nlohmann::json& T = im["T_cam_world"];
    nlohmann::json t = T;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T[r][c] = t[c][r];
  });
  EXPECT_TRUE(contains(m, "image 1 (images/train_0001.png)")) << m;
  EXPECT_TRUE(contains(m, "last row")) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

TEST(DatasetFormat, PoseWithABadLastRowIsRefused) {
  const std::string m = load_edited("lastrow", [](nlohmann::json& im) { im["T_cam_world"][3][3] = 2.0; });
  EXPECT_TRUE(contains(m, "image 1")) << m;
  EXPECT_TRUE(contains(m, "not [0 0 0 1]")) << m;
  const std::string m2 = load_edited("lastrow2", [](nlohmann::json& im) { im["T_cam_world"][3][0] = 0.25; });
  EXPECT_TRUE(contains(m2, "not [0 0 0 1]")) << m2;
}

TEST(DatasetFormat, PositionThatIsNotTheCameraCentreIsRefused) {
  // The pose stays valid; only the recorded centre moves 5 cm.
  const std::string m =
      load_edited("position", [](nlohmann::json& im) { im["position"][0] = im["position"][0].get<double>() + 0.05; });
  EXPECT_TRUE(contains(m, "image 1 (images/train_0001.png)")) << m;
  EXPECT_TRUE(contains(m, "position")) << m;
  EXPECT_TRUE(contains(m, "-R^T t")) << m;
  // The centre of the sample pose is not the origin, so a position of zero is refused as well.
  EXPECT_TRUE(contains(load_edited("zero", [](nlohmann::json& im) { im["position"] = {0, 0, 0}; }), "position"));
}

TEST(DatasetFormat, ConsistentPoseAndPositionLoad) {
  // Unchanged, and with the position rounded to 0.1 mm as a hand-written file might be.
  EXPECT_EQ(load_edited("good", [](nlohmann::json&) {}), "");
  EXPECT_EQ(load_edited("rounded",
                        [](nlohmann::json& im) {
                          for (auto& v : im["position"]) v = std::round(v.get<double>() * 1e4) / 1e4;
                        }),
            "");
  // The loaded position is the camera centre the pose implies.
  const fs::path dir = temp_dir("centre");
  write_intersection_record((dir / "i.json").string(), sample_record());
  const IntersectionRecord r = read_intersection_record((dir / "i.json").string());
  for (const auto& im : r.images) EXPECT_LT((im.position - im.T_cam_world.centre()).norm(), 1e-12);
  fs::remove_all(dir);
}

TEST(DatasetFormat, EvaluationSplitsMapToCaptureSplits) {
  EXPECT_EQ(capture_split_of("T1-T7"), "test");
  EXPECT_EQ(capture_split_of("T10"), "test");
  EXPECT_EQ(capture_split_of("T1-T7_hard"), "test_hard");
  EXPECT_EQ(capture_split_of("train"), "train");
  // Any other name is a dataset's own split: its images carry that name.
  EXPECT_EQ(capture_split_of("T8"), "T8");
  EXPECT_EQ(capture_split_of("harbour"), "harbour");
  EXPECT_EQ(capture_split_of("test"), "test");
  EXPECT_THROW(capture_split_of(""), Error);
  IntersectionRecord r = sample_record();
  r.images[1].split = "test_hard";
  EXPECT_EQ(images_of_split(r, "train"), (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(images_of_split(r, "test_hard"), (std::vector<std::size_t>{1}));
  EXPECT_TRUE(images_of_split(r, "test").empty());
  r.images[2].split = "harbour";
  EXPECT_EQ(images_of_split(r, "harbour"), (std::vector<std::size_t>{2}));
  EXPECT_TRUE(images_of_split(r, "validation").empty());
  EXPECT_THROW(images_of_split(r, ""), Error);
}

namespace {

// A camera at `centre` looking along yaw (about z from +x) and downward pitch, no roll, as the
// generator places its cameras.
nlohmann::json pose_rows(const Eigen::Vector3d& centre, double yaw_deg, double pitch_deg) {
  const double y = yaw_deg * M_PI / 180, p = pitch_deg * M_PI / 180;
  const Eigen::Vector3d forward(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), -std::sin(p));
  const Eigen::Vector3d right(std::sin(y), -std::cos(y), 0.0);
  Eigen::Matrix3d R;
  R.row(0) = right.transpose();
  R.row(1) = forward.cross(right).transpose();
  R.row(2) = forward.transpose();
  const Eigen::Vector3d t = -R * centre;
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({R(r, 0), R(r, 1), R(r, 2), t(r)});
  rows.push_back({0, 0, 0, 1});
  return rows;
}

nlohmann::json minimal_image(const std::string& file, const std::string& split, const nlohmann::json& pose) {
  return {{"image", file},
          {"split", split},
          {"intrinsics", {{"fx", 100.0}, {"fy", 100.0}, {"cx", 63.5}, {"cy", 35.5}, {"width", 128}, {"height", 72}}},
          {"T_cam_world", pose}};
}

// An intersection.json with only the required fields, as another tool would write it: images
// of the split "harbour" and "train", interleaved.
nlohmann::json minimal_record() {
  nlohmann::json images = nlohmann::json::array();
  images.push_back(minimal_image("cam/a.png", "harbour", pose_rows({1, 2, 6.5}, 30, 20)));
  images.push_back(minimal_image("cam/b.png", "train", pose_rows({-3, 4, 5}, -45, 10)));
  images.push_back(minimal_image("cam/c.png", "harbour", pose_rows({0, -7, 8}, 180, 35)));
  return {{"format_version", 1}, {"name", "harbour_cam"}, {"map", {{"file", "map.ply"}}}, {"images", images}};
}

nlohmann::json minimal_index() {
  return nlohmann::json::parse(
      R"({"format_version": 1, "intersections": [{"name": "harbour_cam"}], "splits": {"harbour": ["harbour_cam"]}})");
}

// Writes `j` to `file` in a fresh folder and reads it with `read`: the error, or "" when it loads.
template <class Read>
std::string load_json(const std::string& name, const nlohmann::json& j, Read read) {
  const fs::path dir = temp_dir(name);
  const std::string path = (dir / "file.json").string();
  std::ofstream(path) << j.dump(1);
  std::string message;
  try {
    read(path);
  } catch (const Error& e) {
    message = e.what();
  }
  fs::remove_all(dir);
  return message;
}

std::string load_record(const std::string& name, const nlohmann::json& j) {
  return load_json(name, j, [](const std::string& p) { (void)read_intersection_record(p); });
}

std::string load_index(const std::string& name, const nlohmann::json& j) {
  return load_json(name, j, [](const std::string& p) { (void)read_dataset_index(p); });
}

}  // namespace

TEST(DatasetFormat, MinimalRecordLoadsWithDefaults) {
  const fs::path dir = temp_dir("minimal");
  std::ofstream(dir / "intersection.json") << minimal_record().dump(1);
  const IntersectionRecord r = read_intersection_record((dir / "intersection.json").string());
  fs::remove_all(dir);
  EXPECT_EQ(r.name, "harbour_cam");
  EXPECT_EQ(r.map, "map.ply");
  EXPECT_EQ(r.style, "");
  EXPECT_EQ(r.role, "");
  EXPECT_TRUE(r.style_seen);
  EXPECT_EQ(r.seed, 0u);
  EXPECT_EQ(r.map_points, 0u);
  EXPECT_EQ(r.crop_min, Eigen::Vector3f::Zero());
  EXPECT_EQ(r.crop_max, Eigen::Vector3f::Zero());
  EXPECT_EQ(r.voxel_size, 0.f);
  EXPECT_EQ(r.lidar_rays, 0u);
  EXPECT_EQ(r.lidar_returns, 0u);
  EXPECT_EQ(r.lidar_drive_m, 0.0);
  EXPECT_TRUE(r.tiles.empty());
  ASSERT_EQ(r.images.size(), 3u);
  // index: position within its own split; capture group: the index.
  const int index[] = {0, 0, 1};
  const Eigen::Vector3d centre[] = {{1, 2, 6.5}, {-3, 4, 5}, {0, -7, 8}};
  const double yaw[] = {30, 315, 180}, pitch[] = {20, 10, 35};
  for (std::size_t i = 0; i < 3; ++i) {
    const ImageRecord& im = r.images[i];
    EXPECT_EQ(im.depth, "") << i;
    EXPECT_EQ(im.index, index[i]) << i;
    EXPECT_EQ(im.capture_group, index[i]) << i;
    EXPECT_LT((im.position - centre[i]).norm(), 1e-9) << i;
    EXPECT_NEAR(im.height, centre[i].z(), 1e-9) << i;
    EXPECT_NEAR(im.yaw_deg, yaw[i], 1e-9) << i;
    EXPECT_NEAR(im.pitch_deg, pitch[i], 1e-9) << i;
  }
  EXPECT_EQ(r.images[1].split, "train");
  EXPECT_EQ(images_of_split(r, "harbour"), (std::vector<std::size_t>{0, 2}));
}

TEST(DatasetFormat, PresentOptionalFieldsAreRead) {
  // What a record gives overrides the defaults, and a given position is still checked.
  nlohmann::json j = minimal_record();
  nlohmann::json& im = j["images"][2];
  im["index"] = 7;
  im["capture_group"] = 3;
  im["height"] = 7.5;
  im["depth"] = "depth/c.png";
  im["position"] = {0, -7, 8};
  const fs::path dir = temp_dir("present");
  std::ofstream(dir / "intersection.json") << j.dump(1);
  const IntersectionRecord r = read_intersection_record((dir / "intersection.json").string());
  fs::remove_all(dir);
  EXPECT_EQ(r.images[2].index, 7);
  EXPECT_EQ(r.images[2].capture_group, 3);
  EXPECT_EQ(r.images[2].height, 7.5);
  EXPECT_EQ(r.images[2].depth, "depth/c.png");
  im["position"] = {0, -7, 8.5};
  EXPECT_TRUE(contains(load_record("moved", j), "-R^T t"));
}

TEST(DatasetFormat, MinimalIndexLoadsWithDefaults) {
  const fs::path dir = temp_dir("minimal_index");
  std::ofstream(dir / "dataset.json") << minimal_index().dump(1);
  const Dataset ds(dir.string());
  fs::remove_all(dir);
  const DatasetIndex& idx = ds.index();
  EXPECT_EQ(idx.generator, "");
  EXPECT_EQ(idx.generator_version, "");
  EXPECT_EQ(idx.preset, "");
  EXPECT_EQ(idx.seed, 0u);
  EXPECT_TRUE(idx.styles.empty());
  EXPECT_EQ(idx.settings_json, "");
  ASSERT_EQ(idx.intersections.size(), 1u);
  EXPECT_EQ(idx.intersections[0].name, "harbour_cam");
  EXPECT_EQ(idx.intersections[0].style, "");
  EXPECT_EQ(idx.intersections[0].role, "");
  EXPECT_TRUE(idx.intersections[0].splits.empty());
  EXPECT_EQ(idx.intersections[0].images, 0u);
  EXPECT_EQ(idx.splits.at("harbour"), std::vector<std::string>{"harbour_cam"});
}

TEST(DatasetFormat, MissingRequiredFieldsAreRefused) {
  const std::vector<std::pair<std::string, std::function<void(nlohmann::json&)>>> record_edits = {
      {"format_version", [](nlohmann::json& j) { j.erase("format_version"); }},
      {"name", [](nlohmann::json& j) { j.erase("name"); }},
      {"map", [](nlohmann::json& j) { j.erase("map"); }},
      {"file", [](nlohmann::json& j) { j["map"].erase("file"); }},
      {"images", [](nlohmann::json& j) { j.erase("images"); }},
      {"image", [](nlohmann::json& j) { j["images"][1].erase("image"); }},
      {"split", [](nlohmann::json& j) { j["images"][1].erase("split"); }},
      {"intrinsics", [](nlohmann::json& j) { j["images"][1].erase("intrinsics"); }},
      {"cy", [](nlohmann::json& j) { j["images"][1]["intrinsics"].erase("cy"); }},
      {"T_cam_world", [](nlohmann::json& j) { j["images"][1].erase("T_cam_world"); }},
  };
  for (const auto& [key, edit] : record_edits) {
    nlohmann::json j = minimal_record();
    edit(j);
    const std::string m = load_record("missing_" + key, j);
    EXPECT_TRUE(contains(m, "missing field '" + key + "'")) << key << ": " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  const std::vector<std::pair<std::string, std::function<void(nlohmann::json&)>>> index_edits = {
      {"format_version", [](nlohmann::json& j) { j.erase("format_version"); }},
      {"intersections", [](nlohmann::json& j) { j.erase("intersections"); }},
      {"name", [](nlohmann::json& j) { j["intersections"][0].erase("name"); }},
      {"splits", [](nlohmann::json& j) { j.erase("splits"); }},
  };
  for (const auto& [key, edit] : index_edits) {
    nlohmann::json j = minimal_index();
    edit(j);
    const std::string m = load_index("missing_index_" + key, j);
    EXPECT_TRUE(contains(m, "missing field '" + key + "'")) << key << ": " << m;
  }
}

TEST(DatasetFormat, OptionalFieldsOfTheWrongTypeAreRefused) {
  // Absent is fine; present must be right.
  const std::vector<std::pair<std::string, std::function<void(nlohmann::json&)>>> record_edits = {
      {"depth", [](nlohmann::json& j) { j["images"][1]["depth"] = 5; }},
      {"index", [](nlohmann::json& j) { j["images"][1]["index"] = "first"; }},
      {"capture_group", [](nlohmann::json& j) { j["images"][1]["capture_group"] = 1e20; }},
      {"height", [](nlohmann::json& j) { j["images"][1]["height"] = "high"; }},
      {"yaw_deg", [](nlohmann::json& j) { j["images"][1]["yaw_deg"] = nullptr; }},
      {"position",
       [](nlohmann::json& j) {
         j["images"][1]["position"] = {"x", 4, 5};
       }},
      {"style", [](nlohmann::json& j) { j["style"] = 3; }},
      {"style_seen", [](nlohmann::json& j) { j["style_seen"] = "yes"; }},
      {"seed", [](nlohmann::json& j) { j["seed"] = -1; }},
      {"points", [](nlohmann::json& j) { j["map"]["points"] = -4096.5; }},
      {"crop_min",
       [](nlohmann::json& j) {
         j["map"]["crop_min"] = {"x", 0, 0};
       }},
      {"voxel_size", [](nlohmann::json& j) { j["map"]["voxel_size"] = "fine"; }},
      {"tiles",
       [](nlohmann::json& j) {
         j["tiles"] = nlohmann::json::object({{"index", 0}});
       }},
  };
  for (const auto& [key, edit] : record_edits) {
    nlohmann::json j = minimal_record();
    edit(j);
    const std::string m = load_record("typed_" + key, j);
    EXPECT_FALSE(m.empty()) << key;
    // Vectors are named by where they are, not by key.
    if (key != "position" && key != "crop_min") {
      EXPECT_TRUE(contains(m, "'" + key + "'")) << key << ": " << m;
    }
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  const std::vector<std::pair<std::string, std::function<void(nlohmann::json&)>>> index_edits = {
      {"seed", [](nlohmann::json& j) { j["seed"] = "x"; }},
      {"generator", [](nlohmann::json& j) { j["generator"] = 1; }},
      {"styles", [](nlohmann::json& j) { j["styles"] = 3; }},
      {"style", [](nlohmann::json& j) { j["intersections"][0]["style"] = 1; }},
      {"images", [](nlohmann::json& j) { j["intersections"][0]["images"] = -2; }},
      {"intersections",
       [](nlohmann::json& j) {
         j["intersections"] = nlohmann::json::object({{"name", "harbour_cam"}});
       }},
  };
  for (const auto& [key, edit] : index_edits) {
    nlohmann::json j = minimal_index();
    edit(j);
    const std::string m = load_index("typed_index_" + key, j);
    EXPECT_TRUE(contains(m, "'" + key + "'")) << key << ": " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}
