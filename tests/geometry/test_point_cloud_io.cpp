#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/point_cloud_io.hpp"

namespace trafficloc {
namespace {

// A per-process scratch folder, removed when the test program exits.
struct ScratchDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("trafficloc_test_io_" + std::to_string(::getpid()));
  ScratchDir() { std::filesystem::create_directories(path); }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

std::filesystem::path temp_dir() {
  static ScratchDir dir;
  return dir.path;
}

PointCloud random_cloud(std::size_t n, bool with_intensity, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-100.f, 100.f);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.xyz.emplace_back(u(rng), u(rng), u(rng));
    if (with_intensity) c.intensity.push_back(std::abs(u(rng)));
  }
  return c;
}

struct Case {
  std::string ext;
  bool binary;
  bool intensity;
};

class RoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(RoundTrip, KeepsPointsAndIntensity) {
  const Case c = GetParam();
  const PointCloud cloud = random_cloud(257, c.intensity, 7);
  const auto path = temp_dir() / ("cloud" + std::string(c.binary ? "_bin" : "_txt") +
                                  (c.intensity ? "_i" : "") + c.ext);
  write_point_cloud(path.string(), cloud, c.binary);
  const PointCloud back = read_point_cloud(path.string());
  ASSERT_EQ(back.size(), cloud.size());
  ASSERT_EQ(back.has_intensity(), c.intensity);
  // ASCII files print a limited number of digits.
  const float tol = c.binary ? 0.f : 1e-3f;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_LE((back.xyz[i] - cloud.xyz[i]).cwiseAbs().maxCoeff(), tol) << i;
    if (c.intensity) {
      EXPECT_NEAR(back.intensity[i], cloud.intensity[i], tol) << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(Case{".pcd", true, false}, Case{".pcd", false, false},
                                           Case{".pcd", true, true}, Case{".pcd", false, true},
                                           Case{".ply", true, false}, Case{".ply", false, true},
                                           Case{".PLY", true, true}));

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

const char* kPcdHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

TEST(PointCloudIo, NonFiniteIsAnErrorOrDropped) {
  const auto path = temp_dir() / "nan.pcd";
  write_text(path, std::string(kPcdHeader) +
                       "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
                       "1 2 3\nnan 0 0\n4 5 6\n");
  EXPECT_THROW(read_point_cloud(path.string()), Error);
  PointCloudReadReport report;
  const PointCloud c = read_point_cloud(path.string(), {.drop_non_finite = true}, &report);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(report.points_in_file, 3u);
  EXPECT_EQ(report.dropped_non_finite, 1u);
  EXPECT_EQ(c.xyz[1], Eigen::Vector3f(4, 5, 6));
}

TEST(PointCloudIo, ReadsOtherFieldTypes) {
  // Double coordinates (large maps) and 8-bit intensities are converted, not left at zero.
  const auto ply = temp_dir() / "double.ply";
  write_text(ply,
             "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
             "property double z\nproperty uchar intensity\nend_header\n"
             "100000.25 -2.5 3 200\n1 2 3 7\n");
  const PointCloud a = read_point_cloud(ply.string());
  ASSERT_EQ(a.size(), 2u);
  ASSERT_TRUE(a.has_intensity());
  EXPECT_FLOAT_EQ(a.xyz[0].x(), 100000.25f);
  EXPECT_FLOAT_EQ(a.xyz[0].y(), -2.5f);
  EXPECT_FLOAT_EQ(a.intensity[0], 200.f);
  EXPECT_FLOAT_EQ(a.intensity[1], 7.f);

  const auto pcd = temp_dir() / "u8.pcd";
  write_text(pcd,
             "VERSION 0.7\nFIELDS x y z intensity\nSIZE 8 8 8 1\nTYPE F F F U\nCOUNT 1 1 1 1\n"
             "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
             "1.5 2.5 3.5 9\n-1 -2 -3 255\n");
  const PointCloud b = read_point_cloud(pcd.string());
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b.xyz[1], Eigen::Vector3f(-1, -2, -3));
  EXPECT_FLOAT_EQ(b.intensity[1], 255.f);
}

TEST(PointCloudIo, RejectsBadFiles) {
  const auto dir = temp_dir();
  EXPECT_THROW(read_point_cloud((dir / "missing.pcd").string()), Error);
  EXPECT_THROW(read_point_cloud((dir / "cloud.xyz").string()), Error);

  const auto empty = dir / "empty.pcd";
  write_text(empty, std::string(kPcdHeader) +
                        "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
  EXPECT_THROW(read_point_cloud(empty.string()), Error);

  const auto garbage = dir / "garbage.ply";
  write_text(garbage, "this is not a point cloud\n");
  EXPECT_THROW(read_point_cloud(garbage.string()), Error);

  const auto all_nan = dir / "all_nan.pcd";
  write_text(all_nan, std::string(kPcdHeader) +
                          "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n"
                          "nan nan nan\n");
  EXPECT_THROW(read_point_cloud(all_nan.string(), {.drop_non_finite = true}), Error);

  EXPECT_THROW(write_point_cloud((dir / "e.pcd").string(), PointCloud{}), Error);
  PointCloud bad = random_cloud(3, false, 1);
  bad.intensity = {1.f};
  EXPECT_THROW(write_point_cloud((dir / "b.pcd").string(), bad), Error);
  EXPECT_THROW(write_point_cloud((dir / "b.txt").string(), random_cloud(3, false, 1)), Error);
}

// Files that are not what they claim end in a one-line error naming the problem (PCL's readers
// crashed on several of these before the headers were checked).
TEST(PointCloudIo, RejectsMalformedHeadersBeforePcl) {
  const auto dir = temp_dir();
  auto expect_message = [](const std::filesystem::path& file, const std::string& part) {
    try {
      read_point_cloud(file.string());
      ADD_FAILURE() << file << " was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  std::mt19937 rng(3);
  std::string noise(3000, '\0');
  for (char& c : noise) c = char(rng());
  write_text(dir / "noise.pcd", noise);
  expect_message(dir / "noise.pcd", "not a text header");
  write_text(dir / "text.pcd", "hello world\n");
  expect_message(dir / "text.pcd", "no 'DATA' line");
  write_text(dir / "zero.pcd", "");
  expect_message(dir / "zero.pcd", "no 'DATA' line");
  write_text(dir / "mismatch.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  expect_message(dir / "mismatch.pcd", "3 FIELDS but 2 SIZE");
  write_text(dir / "points.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 5\nDATA ascii\n1 2 3\n");
  expect_message(dir / "points.pcd", "POINTS 5 differs");
  write_text(dir / "short.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000\nHEIGHT 1\nPOINTS 1000\nDATA binary\n" + std::string(100, 'a'));
  expect_message(dir / "short.pcd", "truncated");
  write_text(dir / "noise.ply", noise);
  expect_message(dir / "noise.ply", "not a PLY file");
  // A real binary PLY cut short.
  const auto ply = dir / "cut.ply";
  write_point_cloud(ply.string(), random_cloud(500, false, 2), true);
  std::filesystem::resize_file(ply, std::filesystem::file_size(ply) - 1000);
  expect_message(ply, "truncated");
  const auto pcd = dir / "cut.pcd";
  write_point_cloud(pcd.string(), random_cloud(500, true, 2), true);
  std::filesystem::resize_file(pcd, std::filesystem::file_size(pcd) - 1000);
  expect_message(pcd, "truncated");
}

}  // namespace
}  // namespace trafficloc
