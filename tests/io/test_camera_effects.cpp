// Camera effects on images with known statistics: no effect changes nothing, blur keeps a flat
// image's level and smooths a checkerboard, noise has the asked standard deviation and repeats
// with its seed, JPEG stays close at high quality and degrades at low quality, bad strengths
// are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/io/camera_effects.hpp"

using namespace trafficloc;

namespace {

// Cells of 200 and 50; coloured: the channels differ (green half, blue inverted).
RgbImage checkerboard(int w, int h, int cell, bool coloured = true) {
  RgbImage im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t v = ((x / cell + y / cell) % 2) ? 200 : 50;
      std::uint8_t* p = im.at(x, y);
      p[0] = v, p[1] = coloured ? std::uint8_t(v / 2) : v, p[2] = coloured ? std::uint8_t(255 - v) : v;
    }
  return im;
}

RgbImage flat(int w, int h, std::uint8_t v) {
  RgbImage im(w, h);
  std::fill(im.rgb.begin(), im.rgb.end(), v);
  return im;
}

double stddev_from(const RgbImage& a, const RgbImage& b) {
  double s2 = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) s2 += std::pow(double(a.rgb[i]) - b.rgb[i], 2);
  return std::sqrt(s2 / double(a.rgb.size()));
}

double psnr(const RgbImage& a, const RgbImage& b) { return 20 * std::log10(255.0 / stddev_from(a, b)); }

}  // namespace

TEST(CameraEffects, NoneChangesNothing) {
  RgbImage im = checkerboard(33, 17, 4);
  const RgbImage before = im;
  apply_camera_effects(im, CameraEffects{}, 1);
  EXPECT_EQ(im.rgb, before.rgb);
}

TEST(CameraEffects, BlurKeepsAFlatLevelAndSmoothsEdges) {
  RgbImage level = flat(40, 30, 117);
  CameraEffects blur;
  blur.blur_sigma = 1.2;
  apply_camera_effects(level, blur, 1);
  EXPECT_EQ(level.rgb, flat(40, 30, 117).rgb);
  const RgbImage sharp = checkerboard(64, 48, 8);
  RgbImage soft = sharp;
  apply_camera_effects(soft, blur, 1);
  // Across a vertical edge (x = 7 | 8 in row 3) the step shrinks; inside a cell it stays.
  const int step_sharp = std::abs(int(sharp.at(8, 3)[0]) - sharp.at(7, 3)[0]);
  const int step_soft = std::abs(int(soft.at(8, 3)[0]) - soft.at(7, 3)[0]);
  EXPECT_LT(step_soft, step_sharp / 2);
  EXPECT_NEAR(int(soft.at(3, 3)[0]), int(sharp.at(3, 3)[0]), 1) << "a cell's centre, 4.5 px (3.75 sigma) from any edge";
}

TEST(CameraEffects, NoiseHasItsStandardDeviationAndRepeatsWithTheSeed) {
  const RgbImage grey = flat(200, 100, 128);
  CameraEffects noise;
  noise.noise_sigma = 4.0;
  RgbImage a = grey, b = grey, c = grey;
  apply_camera_effects(a, noise, 7);
  apply_camera_effects(b, noise, 7);
  apply_camera_effects(c, noise, 8);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_NE(a.rgb, c.rgb);
  // Rounding to levels adds 1/12 of a level's variance.
  EXPECT_NEAR(stddev_from(a, grey), std::sqrt(16.0 + 1.0 / 12), 0.1);
  double mean = 0;
  for (std::uint8_t v : a.rgb) mean += v;
  EXPECT_NEAR(mean / double(a.rgb.size()), 128.0, 0.1);
}

TEST(CameraEffects, JpegIsCloseAtHighQualityAndWorseAtLow) {
  // Grey: JPEG keeps luma at full resolution and halves the chroma's (a coloured board at this
  // cell size loses its colour edges at any quality).
  const RgbImage sharp = checkerboard(64, 48, 5, false);
  RgbImage high = sharp, low = sharp;
  CameraEffects q95, q10;
  q95.jpeg_quality = 95, q10.jpeg_quality = 10;
  apply_camera_effects(high, q95, 1);
  apply_camera_effects(low, q10, 1);
  EXPECT_GT(psnr(high, sharp), 30.0);
  EXPECT_LT(psnr(low, sharp), psnr(high, sharp) - 5);
  // A uniform colour survives (chroma is subsampled, not lost).
  RgbImage orange(32, 24);
  for (int i = 0; i < 32 * 24; ++i) orange.rgb[3 * i] = 200, orange.rgb[3 * i + 1] = 100, orange.rgb[3 * i + 2] = 55;
  RgbImage coded = orange;
  apply_camera_effects(coded, q95, 1);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(int(coded.at(13, 9)[c]), int(orange.at(13, 9)[c]), 3) << "channel " << c;
}

TEST(CameraEffects, BadStrengthsAndEmptyImagesAreRefused) {
  RgbImage im = flat(8, 8, 10);
  CameraEffects e;
  e.blur_sigma = -1;
  EXPECT_THROW(apply_camera_effects(im, e, 1), Error);
  e = {};
  e.noise_sigma = std::nan("");
  EXPECT_THROW(apply_camera_effects(im, e, 1), Error);
  e = {};
  e.jpeg_quality = 101;
  EXPECT_THROW(apply_camera_effects(im, e, 1), Error);
  e.jpeg_quality = 50;
  RgbImage empty;
  EXPECT_THROW(apply_camera_effects(empty, e, 1), Error);
}
