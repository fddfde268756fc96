#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "trafficloc/core/error.hpp"
#include "trafficloc/io/image.hpp"

namespace fs = std::filesystem;
using namespace trafficloc;

namespace {
fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("trafficloc_io_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p;
}
std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
}  // namespace

TEST(ImageIo, PngRoundTripKeepsEveryPixelAndChannelOrder) {
  const fs::path dir = temp_dir("png");
  RgbImage im(37, 23);
  for (int v = 0; v < im.height; ++v)
    for (int u = 0; u < im.width; ++u) {
      im.at(u, v)[0] = std::uint8_t(u * 7);
      im.at(u, v)[1] = std::uint8_t(v * 11);
      im.at(u, v)[2] = std::uint8_t((u * v) % 251);
    }
  write_png((dir / "a.png").string(), im);
  const RgbImage back = read_png((dir / "a.png").string());
  ASSERT_EQ(back.width, im.width);
  ASSERT_EQ(back.height, im.height);
  EXPECT_EQ(back.rgb, im.rgb);
  // Same image, same bytes.
  write_png((dir / "b.png").string(), im);
  EXPECT_EQ(bytes(dir / "a.png"), bytes(dir / "b.png"));
  fs::remove_all(dir);
}

TEST(ImageIo, DepthPngStoresMillimetresAndMarksEmptyPixels) {
  const fs::path dir = temp_dir("depth");
  DepthMap d;
  d.width = 5, d.height = 2;
  d.depth = {0.f, 1.2345f, 10.0f, 65.5f, 200.f, std::numeric_limits<float>::infinity(), -1.f, 0.0004f, 3.0f, 42.4246f};
  write_depth_png((dir / "d.png").string(), d);
  const DepthMap back = read_depth_png((dir / "d.png").string());
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 2);
  EXPECT_EQ(back.depth[0], 0.f);                      // no surface
  EXPECT_NEAR(back.depth[1], 1.2345f, 0.0005f);       // rounded to mm
  EXPECT_NEAR(back.depth[2], 10.0f, 1e-6f);
  EXPECT_NEAR(back.depth[3], 65.5f, 0.0005f);
  EXPECT_NEAR(back.depth[4], 65.535f, 1e-5f);         // saturates
  EXPECT_EQ(back.depth[5], 0.f);                      // infinity: no surface
  EXPECT_EQ(back.depth[6], 0.f);                      // negative: no surface
  EXPECT_NEAR(back.depth[7], 0.001f, 1e-6f);          // tiny but present stays present
  EXPECT_NEAR(back.depth[9], 42.425f, 0.0005f);
  fs::remove_all(dir);
}

TEST(ImageIo, BadInputThrows) {
  EXPECT_THROW(read_png("/nonexistent/x.png"), Error);
  EXPECT_THROW(read_depth_png("/nonexistent/x.png"), Error);
  RgbImage bad;
  bad.width = 4, bad.height = 4;  // no pixels
  EXPECT_THROW(write_png("/tmp/never.png", bad), Error);
  const fs::path dir = temp_dir("rgbdepth");
  RgbImage rgb(4, 4);
  write_png((dir / "rgb.png").string(), rgb);
  EXPECT_THROW(read_depth_png((dir / "rgb.png").string()), Error);  // not 16-bit
  fs::remove_all(dir);
}
