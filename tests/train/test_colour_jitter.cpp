// Colour jitter against hand-computed pixels and OpenCV's HSV conversion.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/train/camera_augmentation.hpp"
#include "trafficloc/train/colour_jitter.hpp"

namespace trafficloc::train {
namespace {

RgbImage random_image(int w, int h, std::uint64_t seed) {
  RgbImage im(w, h);
  std::mt19937_64 rng(seed);
  for (auto& v : im.rgb) v = std::uint8_t(rng() % 256);
  return im;
}

TEST(ColourJitter, IdentityFactorsChangeNothing) {
  const RgbImage im = random_image(17, 5, 1);
  RgbImage out = im;
  apply_colour_jitter(out, {});
  EXPECT_EQ(out.rgb, im.rgb);
}

TEST(ColourJitter, BrightnessContrastSaturationHandCases) {
  RgbImage im(2, 1);
  im.rgb = {100, 50, 200, 0, 0, 0};
  RgbImage b = im;
  apply_colour_jitter(b, {1.5, 1, 1, 0});
  EXPECT_EQ(b.rgb, (std::vector<std::uint8_t>{150, 75, 255, 0, 0, 0}));  // 300 clamps to 255
  // Contrast 0: every pixel becomes the image's mean grey.
  RgbImage c = im;
  apply_colour_jitter(c, {1, 0, 1, 0});
  const double mean = (0.299 * 100 + 0.587 * 50 + 0.114 * 200) / 2;
  for (std::uint8_t v : c.rgb) EXPECT_NEAR(v, mean, 0.5);
  // Saturation 0: each pixel becomes its own grey.
  RgbImage s = im;
  apply_colour_jitter(s, {1, 1, 0, 0});
  const double g = 0.299 * 100 + 0.587 * 50 + 0.114 * 200;
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(s.rgb[ch], g, 0.5);
  for (int ch = 3; ch < 6; ++ch) EXPECT_EQ(s.rgb[ch], 0);
}

TEST(ColourJitter, HueRotationAgreesWithOpenCv) {
  const RgbImage im = random_image(31, 7, 2);
  for (double shift : {-0.1, 0.05, 1.0 / 3, 0.5}) {
    RgbImage ours = im;
    apply_colour_jitter(ours, {1, 1, 1, shift});
    cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.rgb.data())), f, hsv, back;
    rgb.convertTo(f, CV_32FC3, 1.0 / 255);
    cv::cvtColor(f, hsv, cv::COLOR_RGB2HSV);  // float: H in degrees [0, 360)
    for (int y = 0; y < hsv.rows; ++y)
      for (int x = 0; x < hsv.cols; ++x) {
        float& h = hsv.at<cv::Vec3f>(y, x)[0];
        h = float(std::fmod(h + shift * 360 + 720, 360.0));
      }
    cv::cvtColor(hsv, back, cv::COLOR_HSV2RGB);
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(ours.at(x, y)[c], back.at<cv::Vec3f>(y, x)[c] * 255, 1.01) << "shift " << shift;
  }
  // Pure red rotated by a third of the circle is pure green.
  RgbImage red(1, 1);
  red.rgb = {255, 0, 0};
  apply_colour_jitter(red, {1, 1, 1, 1.0 / 3});
  EXPECT_EQ(red.rgb, (std::vector<std::uint8_t>{0, 255, 0}));
}

TEST(ColourJitter, RandomFactorsStayInRangeAndRepeatWithTheSeed) {
  const ColourJitterOptions o;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const ColourJitterFactors f = random_colour_jitter(o, seed);
    EXPECT_GE(f.brightness, 0.8);
    EXPECT_LE(f.brightness, 1.2);
    EXPECT_GE(f.saturation, 0.8);
    EXPECT_LE(std::abs(f.hue), 0.1);
    const ColourJitterFactors g = random_colour_jitter(o, seed);
    EXPECT_EQ(f.contrast, g.contrast);
  }
  ColourJitterOptions bad;
  bad.hue = 0.6;
  EXPECT_THROW(random_colour_jitter(bad, 1), Error);
  bad = {};
  bad.contrast = -0.1;
  EXPECT_THROW(random_colour_jitter(bad, 1), Error);
}

TEST(CameraAugmentation, ProbabilitiesRangesAndSeeds) {
  CameraAugmentationOptions o;
  o.probability = 0;
  EXPECT_FALSE(random_camera_effects(o, 3).any());
  o.probability = 1;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const CameraEffects e = random_camera_effects(o, seed);
    EXPECT_GE(e.blur_sigma, o.blur_min);
    EXPECT_LE(e.blur_sigma, o.blur_max);
    EXPECT_GE(e.noise_sigma, o.noise_min);
    EXPECT_LE(e.noise_sigma, o.noise_max);
    EXPECT_GE(e.jpeg_quality, o.jpeg_min);
    EXPECT_LE(e.jpeg_quality, o.jpeg_max);
  }
  o.probability = 0.5;
  int blurred = 0, noisy = 0, compressed = 0;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    const CameraEffects e = random_camera_effects(o, seed);
    blurred += e.blur_sigma > 0, noisy += e.noise_sigma > 0, compressed += e.jpeg_quality > 0;
  }
  for (int n : {blurred, noisy, compressed}) EXPECT_NEAR(n, 1000, 120);  // 5 standard deviations
  const CameraEffects a = random_camera_effects(o, 11), b = random_camera_effects(o, 11);
  EXPECT_EQ(a.blur_sigma, b.blur_sigma);
  EXPECT_EQ(a.noise_sigma, b.noise_sigma);
  EXPECT_EQ(a.jpeg_quality, b.jpeg_quality);
  o.probability = 1.5;
  EXPECT_THROW(random_camera_effects(o, 1), Error);
  o.probability = 0.5, o.jpeg_max = 101;
  EXPECT_THROW(random_camera_effects(o, 1), Error);
}

}  // namespace
}  // namespace trafficloc::train
