// End-to-end checks of the dataset generator on a tiny dataset: determinism, resume, refusal
// to overwrite, protocol counts, poses, the map's voxel grid and crop, agreement between the
// map and the rendered depth, and the absence of moving objects from the map.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <tuple>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/projection.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/sim/dataset_generator.hpp"
#include "trafficloc/sim/intersection_scene.hpp"

namespace fs = std::filesystem;
using namespace trafficloc;
using namespace trafficloc::sim;

namespace {

GeneratorSettings tiny_settings() {
  GeneratorSettings s = preset_settings("small", 7);
  s.width = 160, s.height = 90;
  s.protocol.test = {2, 8.0, {6.5}, 4, 0.0, {15.0, 30.0}};        // 2 x 2 x 4 x 2 = 32 images
  s.protocol.test_hard = {1, 8.0, {7.5}, 2, 0.0, {20.0, 25.0}};   // 4 images
  s.drive_reach = 30.f;
  s.lidar.speed = 15.0;
  // old_town_01 (seen style, test + test_hard) and downtown_01 (unseen style, test)
  s.intersections = {s.intersections.front(), s.intersections.back()};
  return s;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<fs::path> files_under(const fs::path& root) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), root));
  std::sort(out.begin(), out.end());
  return out;
}

class Generator : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = fs::temp_directory_path() / ("trafficloc_gen_" + std::to_string(::getpid()));
    fs::remove_all(base_);
    fs::create_directories(base_);
    // The dataset every test reads: interrupted after one intersection, then resumed.
    GenerateOptions first;
    first.max_intersections = 1;
    const auto r1 = generate_dataset((base_ / "a").string(), tiny_settings(), first);
    first_generated_ = r1.generated;
    GenerateOptions resume;
    resume.resume = true;
    const auto r2 = generate_dataset((base_ / "a").string(), tiny_settings(), resume);
    resumed_skipped_ = r2.skipped, resumed_generated_ = r2.generated;
  }
  static void TearDownTestSuite() { fs::remove_all(base_); }

  static fs::path base_;
  static int first_generated_, resumed_skipped_, resumed_generated_;
};
fs::path Generator::base_;
int Generator::first_generated_ = 0, Generator::resumed_skipped_ = 0, Generator::resumed_generated_ = 0;

}  // namespace

TEST_F(Generator, SameSeedGivesByteIdenticalDatasetsAfterAResumeAndOnOneThread) {
  EXPECT_EQ(first_generated_, 1);
  EXPECT_EQ(resumed_skipped_, 1);
  EXPECT_EQ(resumed_generated_, 1);
  // In one go, on one thread: the bytes must not depend on the number of threads either.
  GeneratorSettings one_thread = tiny_settings();
  one_thread.threads = 1;
  generate_dataset((base_ / "b").string(), one_thread);
  const auto fa = files_under(base_ / "a"), fb = files_under(base_ / "b");
  ASSERT_EQ(fa, fb);
  EXPECT_GT(fa.size(), 40u);
  for (const auto& f : fa) EXPECT_EQ(bytes(base_ / "a" / f), bytes(base_ / "b" / f)) << f;
}

TEST_F(Generator, OnlySelectedIntersectionsAndUnknownNames) {
  GenerateOptions only;
  only.only = {"downtown_01"};
  const auto r = generate_dataset((base_ / "d").string(), tiny_settings(), only);
  EXPECT_EQ(r.generated, 1);
  EXPECT_TRUE(fs::exists(base_ / "d" / "downtown_01" / "intersection.json"));
  EXPECT_FALSE(fs::exists(base_ / "d" / "old_town_01"));
  // The same files as in the full run.
  for (const auto& f : files_under(base_ / "d" / "downtown_01"))
    EXPECT_EQ(bytes(base_ / "d" / "downtown_01" / f), bytes(base_ / "a" / "downtown_01" / f)) << f;
  GenerateOptions unknown;
  unknown.only = {"atlantis_01"};
  unknown.resume = true;
  EXPECT_THROW(generate_dataset((base_ / "d").string(), tiny_settings(), unknown), Error);
}

TEST_F(Generator, ResumeRedoesAnInterruptedIntersection) {
  // An interrupted run leaves a folder without intersection.json (written last).
  fs::copy(base_ / "a", base_ / "e", fs::copy_options::recursive);
  fs::remove(base_ / "e" / "downtown_01" / "intersection.json");
  fs::remove(base_ / "e" / "downtown_01" / "images" / "test_0005.png");
  std::ofstream(base_ / "e" / "downtown_01" / "images" / "test_0006.png") << "truncated";
  GenerateOptions resume;
  resume.resume = true;
  const auto r = generate_dataset((base_ / "e").string(), tiny_settings(), resume);
  EXPECT_EQ(r.skipped, 1);
  EXPECT_EQ(r.generated, 1);
  const auto fa = files_under(base_ / "a"), fe = files_under(base_ / "e");
  ASSERT_EQ(fa, fe);
  for (const auto& f : fa) EXPECT_EQ(bytes(base_ / "a" / f), bytes(base_ / "e" / f)) << f;
}

TEST_F(Generator, RefusesToOverwriteUnlessAsked) {
  EXPECT_THROW(generate_dataset((base_ / "a").string(), tiny_settings()), Error);
  GeneratorSettings other = tiny_settings();
  other.seed = 8;
  GenerateOptions resume;
  resume.resume = true;
  EXPECT_THROW(generate_dataset((base_ / "a").string(), other, resume), Error);  // other settings
  // A folder that is not a dataset is never deleted.
  fs::create_directories(base_ / "c");
  std::ofstream(base_ / "c" / "notes.txt") << "keep me";
  GenerateOptions overwrite;
  overwrite.overwrite = true;
  EXPECT_THROW(generate_dataset((base_ / "c").string(), tiny_settings(), overwrite), Error);
  EXPECT_TRUE(fs::exists(base_ / "c" / "notes.txt"));
}

TEST_F(Generator, IndexSplitsAndProtocolCounts) {
  const io::Dataset ds((base_ / "a").string());
  const auto& idx = ds.index();
  EXPECT_EQ(idx.splits.at("T1-T7"), std::vector<std::string>{"old_town_01"});
  EXPECT_EQ(idx.splits.at("T1-T7_hard"), std::vector<std::string>{"old_town_01"});
  EXPECT_EQ(idx.splits.at("T10"), std::vector<std::string>{"downtown_01"});
  EXPECT_EQ(idx.styles.size(), 8u);
  const auto rec = ds.intersection("old_town_01");
  std::map<std::string, int> per_split;
  for (const auto& im : rec.images) per_split[im.split]++;
  EXPECT_EQ(per_split["test"], 32);
  EXPECT_EQ(per_split["test_hard"], 4);
  EXPECT_EQ(per_split.count("train"), 0u);
  EXPECT_EQ(ds.intersection("downtown_01").images.size(), 32u);
  const RgbImage im = ds.image(rec, 3);
  EXPECT_EQ(im.width, 160);
  EXPECT_EQ(im.height, 90);
}

TEST_F(Generator, PosesMatchTheirHeightPitchAndYaw) {
  const io::Dataset ds((base_ / "a").string());
  for (const auto& name : {"old_town_01", "downtown_01"}) {
    for (const auto& im : ds.intersection(name).images) {
      const Eigen::Vector3d f = im.T_cam_world.R.row(2).transpose();
      EXPECT_NEAR(im.T_cam_world.centre().z(), im.height, 1e-9);
      EXPECT_NEAR((im.T_cam_world.centre() - im.position).norm(), 0, 1e-9);
      EXPECT_NEAR(std::asin(-f.z()) * 180 / M_PI, im.pitch_deg, 1e-9);
      EXPECT_NEAR(std::remainder(std::atan2(f.y(), f.x()) * 180 / M_PI - im.yaw_deg, 360.0), 0, 1e-9);
      EXPECT_NEAR(im.T_cam_world.R(0, 2), 0, 1e-12);  // no roll
      EXPECT_NEAR(im.K.fx, 0.5 * im.K.width, 1e-9);  // 90 deg horizontal field of view
    }
  }
}

TEST_F(Generator, MapIsOnAVoxelGridInsideTheCrop) {
  const io::Dataset ds((base_ / "a").string());
  for (const auto& name : {"old_town_01", "downtown_01"}) {
    const auto rec = ds.intersection(name);
    const PointCloud map = ds.map(rec);
    ASSERT_EQ(map.size(), rec.map_points);
    EXPECT_GT(map.size(), 20000u);
    EXPECT_TRUE(map.has_intensity());
    std::set<std::tuple<long, long, long>> cells;
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
    for (const auto& p : map.xyz) {
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      cells.emplace(long(std::floor(p.x() / 0.2)), long(std::floor(p.y() / 0.2)), long(std::floor(p.z() / 0.2)));
    }
    // One point per 0.2 m voxel (rounding may put a rare centroid on a cell border).
    EXPECT_GE(double(cells.size()), 0.999 * map.size());
    EXPECT_TRUE((lo.array() >= rec.crop_min.array()).all()) << lo.transpose();
    EXPECT_TRUE((hi.array() <= rec.crop_max.array()).all()) << hi.transpose();
    EXPECT_NEAR(rec.crop_max.x() - rec.crop_min.x(), 100.f, 1e-4f);
    EXPECT_NEAR(rec.crop_max.z() - rec.crop_min.z(), 50.f, 1e-4f);
    // Tiles list valid images, and some tile is seen.
    std::size_t links = 0;
    for (const auto& t : rec.tiles) links += t.images.size();
    EXPECT_GT(links, 0u);
  }
}

TEST_F(Generator, MapPointsAgreeWithTheRenderedDepth) {
  const io::Dataset ds((base_ / "a").string());
  for (const auto& name : {"old_town_01", "downtown_01"}) {
    const auto rec = ds.intersection(name);
    const PointCloud map = ds.map(rec);
    std::size_t consistent = 0, in_front = 0, unoccluded = 0;
    for (std::size_t i = 0; i < rec.images.size(); ++i) {
      const DepthMap depth = ds.depth(rec, i);
      const auto& im = rec.images[i];
      for (const auto& q : project_points(map.xyz, im.K, im.T_cam_world)) {
        if (!q.in_frustum || q.depth > 60) continue;
        const int u = int(std::lround(q.pixel.x())), v = int(std::lround(q.pixel.y()));
        // The depth seen around the point's pixel: at this low resolution one pixel spans
        // metres of ground at grazing angles, so the point is compared with its 3 x 3 range.
        double lo = 1e9, hi = 0;
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du) {
            const int x = std::clamp(u + du, 0, depth.width - 1), y = std::clamp(v + dv, 0, depth.height - 1);
            const double d = depth.at(x, y);
            if (d > 0) lo = std::min(lo, d), hi = std::max(hi, d);
          }
        if (hi <= 0) continue;
        const double tol = 0.15 + 0.01 * q.depth;
        if (q.depth > hi + tol) continue;  // occluded in the image
        ++unoccluded;
        if (q.depth >= lo - tol) ++consistent;
        if (q.depth < lo - 0.5) ++in_front;
      }
    }
    ASSERT_GT(unoccluded, 10000u);
    // Points that are not hidden sit on the rendered surface; the few that float in front of it
    // are map-only parked cars, moving objects' shadows on thin structures and silhouettes.
    EXPECT_GT(double(consistent) / unoccluded, 0.9) << name;
    EXPECT_LT(double(in_front) / unoccluded, 0.05) << name;
  }
}

TEST_F(Generator, MovingObjectsAreAbsentFromTheMapAndMapOnlyCarsPresent) {
  const io::Dataset ds((base_ / "a").string());
  const auto settings = tiny_settings();
  std::size_t near_map_only = 0;
  for (const auto& spec : settings.intersections) {
    const auto rec = ds.intersection(spec.name);
    const PointCloud map = ds.map(rec);
    const IntersectionScene scene = build_intersection_scene(world_style(spec.style), spec.seed);
    std::set<std::uint64_t> keys;
    for (const auto& im : rec.images)
      keys.insert(static_cast<std::uint64_t>(split_from_name(im.split)) * 100000 + im.capture_group);
    std::size_t moving = 0, inside_moving = 0;
    for (auto key : keys) {
      std::vector<ObjectBox> boxes;
      scene.dynamic_objects(key, &boxes);
      moving += boxes.size();
      for (const auto& b : boxes) {
        ObjectBox above = b;  // skip the ground the object stands on
        above.base_z += 0.3f;
        above.size.z() -= 0.3f;
        for (const auto& p : map.xyz) inside_moving += above.contains(p);
      }
    }
    EXPECT_GT(moving, 0u);
    EXPECT_EQ(inside_moving, 0u) << spec.name;
    // Parked cars that left before the images: in the map. Those within 35 m of the centre are
    // beside the LiDAR drive (30 m into every road); the tiny settings' old_town_01 has two,
    // 30 and 33 m out, so the check below always runs.
    for (const auto& b : scene.map_only_boxes) {
      if (b.centre.norm() > 35) continue;
      ++near_map_only;
      ObjectBox above = b;
      above.base_z += 0.3f;
      std::size_t inside = 0;
      for (const auto& p : map.xyz) inside += above.contains(p);
      EXPECT_GT(inside, 20u) << spec.name << ": a map-only car at " << b.centre.transpose();
    }
  }
  ASSERT_GE(near_map_only, 2u) << "the tiny dataset must have map-only cars beside the drive";
}
