// The prepared map file: a round trip keeps every tile bit for bit and localizes to the same
// pose; damaged, foreign and mismatched files are refused with a message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "localize_fixture.hpp"
#include "test_files.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/localize/map_file.hpp"
#include "trafficloc/model/model_loading.hpp"

namespace trafficloc::localize {
namespace {

namespace fs = std::filesystem;

struct Prepared {
  std::unique_ptr<model::TrafficLocNet> net;
  PreparedMap map;
  MapOptions options;
};

const Prepared& prepared() {
  static cpu::CpuBackend be(1);
  static const Prepared p = [] {
    const test::LocalizeFixture& f = test::localize_fixture();
    Prepared out;
    out.net = model::load_model(be, f.trained_model);
    const io::Dataset data(f.dataset);
    out.map = prepare_map(out.net->config, data.map(data.intersection(f.intersection)), out.options);
    return out;
  }();
  return p;
}

using test::expect_error;
using test::temp_file;

TEST(MapFile, RoundTripKeepsEveryTileAndTheSamePose) {
  const Prepared& p = prepared();
  const fs::path path = temp_file("roundtrip.tlmap");
  write_prepared_map(path.string(), p.map, p.net->config, p.options, "map.pcd");
  EXPECT_TRUE(looks_like_prepared_map(path.string()));
  PreparedMapInfo info;
  const PreparedMap back = read_prepared_map(path.string(), p.net->config, &info);
  EXPECT_EQ(info.tiles, p.map.tiles.size());
  EXPECT_EQ(info.points, p.net->config.points);
  EXPECT_EQ(info.source, "map.pcd");
  ASSERT_EQ(back.tiles.size(), p.map.tiles.size());
  for (std::size_t i = 0; i < back.tiles.size(); ++i) {
    EXPECT_EQ(back.tiles[i].min_corner, p.map.tiles[i].min_corner);
    EXPECT_EQ(back.tiles[i].size, p.map.tiles[i].size);
    EXPECT_EQ(back.normalisations[i].offset, p.map.normalisations[i].offset);
    EXPECT_EQ(back.normalisations[i].scale, p.map.normalisations[i].scale);
    EXPECT_EQ(back.inputs[i].points, p.map.inputs[i].points);
    const TileGroups &a = back.inputs[i].groups, &b = p.map.inputs[i].groups;
    EXPECT_EQ(a.centre_indices, b.centre_indices);
    EXPECT_EQ(a.centres, b.centres);
    EXPECT_EQ(a.groups.group_of_point, b.groups.group_of_point);
    EXPECT_EQ(a.groups.members, b.groups.members);
    EXPECT_EQ(a.k, b.k);
    EXPECT_EQ(a.centre_knn, b.centre_knn);
  }
  EXPECT_EQ(back.ground.values().size(), p.map.ground.values().size());
  for (double x : {0.0, 10.0, -20.0})
    EXPECT_EQ(back.ground.at(x, x).value_or(-1e9), p.map.ground.at(x, x).value_or(-1e9));

  const test::LocalizeFixture& f = test::localize_fixture();
  const io::Dataset data(f.dataset);
  const io::IntersectionRecord rec = data.intersection(f.intersection);
  const RgbImage image = data.image(rec, std::size_t(f.image));
  const Localization from_cloud = localize(*p.net, image, rec.images[std::size_t(f.image)].K, p.map);
  const Localization from_file = localize(*p.net, image, rec.images[std::size_t(f.image)].K, back);
  ASSERT_TRUE(from_cloud.ok);
  EXPECT_EQ(from_file.pose.T_cam_world.matrix(), from_cloud.pose.T_cam_world.matrix());
  EXPECT_EQ(from_file.verdict, from_cloud.verdict);
  fs::remove(path);
}

TEST(MapFile, KeepsOnlyTheTilesNearAPrior) {
  const Prepared& p = prepared();
  const Eigen::Vector3f c = p.map.tiles.front().centre();
  const PreparedMap near = tiles_near(p.map, Eigen::Vector2d(c.x(), c.y()), 1.0);
  ASSERT_GE(near.tiles.size(), 1u);
  EXPECT_LT(near.tiles.size(), p.map.tiles.size());
  EXPECT_EQ(near.tiles.size(), near.inputs.size());
  EXPECT_NE(expect_error([&] { tiles_near(p.map, Eigen::Vector2d(1e6, 1e6), 10); }).find("no tile within"),
            std::string::npos);
  EXPECT_EQ(prepared_points(near).size(), near.inputs.front().points.size() * near.tiles.size());
}

TEST(MapFile, RefusesDamagedForeignAndMismatchedFiles) {
  const Prepared& p = prepared();
  const fs::path path = temp_file("damaged.tlmap");
  write_prepared_map(path.string(), p.map, p.net->config, p.options, "map.pcd");
  std::string bytes;
  {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto write = [&](const std::string& b) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(b.data(), std::streamsize(b.size()));
  };
  const model::ModelConfig& config = p.net->config;
  write(bytes.substr(0, bytes.size() / 2));
  EXPECT_FALSE(expect_error([&] { read_prepared_map(path.string(), config); }).empty());
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  write(flipped);
  EXPECT_FALSE(expect_error([&] { read_prepared_map(path.string(), config); }).empty());
  write(bytes);
  model::ModelConfig other = config;
  other.groups = config.groups / 2;
  EXPECT_NE(expect_error([&] { read_prepared_map(path.string(), other); }).find("prepare it again"), std::string::npos);
  // A model file is the same container of another kind.
  const std::string model_message = expect_error([&] { read_prepared_map(test::localize_fixture().trained_model, config); });
  EXPECT_NE(model_message.find("not a prepared map"), std::string::npos) << model_message;
  EXPECT_FALSE(expect_error([&] { read_prepared_map((path.string() + ".missing"), config); }).empty());

  // Records that do not mean a tile: a group index out of range.
  PreparedMap bad = p.map;
  bad.inputs[0].groups.groups.group_of_point[3] = std::uint32_t(config.groups + 7);
  write_prepared_map(path.string(), bad, config, p.options, "map.pcd");
  EXPECT_NE(expect_error([&] { read_prepared_map(path.string(), config); }).find("outside"), std::string::npos);
  fs::remove(path);
}

}  // namespace
}  // namespace trafficloc::localize
