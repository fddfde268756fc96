#include "trafficloc/train/colour_jitter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "trafficloc/core/error.hpp"

namespace trafficloc::train {

namespace {

using Rgb = std::array<double, 3>;  // 0..1

double grey(const Rgb& c) { return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2]; }

// Hue rotation through HSV (H in [0, 1)), as torchvision's adjust_hue.
Rgb rotate_hue(const Rgb& c, double shift) {
  const double mx = std::max({c[0], c[1], c[2]}), mn = std::min({c[0], c[1], c[2]}), chroma = mx - mn;
  if (chroma <= 0) return c;  // grey has no hue
  double h;
  if (mx == c[0])
    h = std::fmod((c[1] - c[2]) / chroma, 6.0);
  else if (mx == c[1])
    h = (c[2] - c[0]) / chroma + 2;
  else
    h = (c[0] - c[1]) / chroma + 4;
  h = h / 6 + shift;
  h -= std::floor(h);
  const double hp = h * 6, x = chroma * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  Rgb out;
  switch (std::min(int(hp), 5)) {
    case 0:
      out = {chroma, x, 0};
      break;
    case 1:
      out = {x, chroma, 0};
      break;
    case 2:
      out = {0, chroma, x};
      break;
    case 3:
      out = {0, x, chroma};
      break;
    case 4:
      out = {x, 0, chroma};
      break;
    default:
      out = {chroma, 0, x};
      break;
  }
  for (double& v : out) v += mn;
  return out;
}

}  // namespace

ColourJitterFactors random_colour_jitter(const ColourJitterOptions& o, std::uint64_t seed) {
  for (double s : {o.brightness, o.contrast, o.saturation})
    TL_CHECK(s >= 0 && s <= 1,
             "colour jitter: brightness, contrast and saturation strengths must lie in [0, 1], got " << s);
  TL_CHECK(o.hue >= 0 && o.hue <= 0.5, "colour jitter: the hue strength must lie in [0, 0.5], got " << o.hue);
  std::mt19937_64 rng(seed);
  auto factor = [&](double s) { return std::uniform_real_distribution<double>(1 - s, 1 + s)(rng); };
  ColourJitterFactors f;
  f.brightness = factor(o.brightness);
  f.contrast = factor(o.contrast);
  f.saturation = factor(o.saturation);
  f.hue = std::uniform_real_distribution<double>(-o.hue, o.hue)(rng);
  return f;
}

void apply_colour_jitter(RgbImage& image, const ColourJitterFactors& f) {
  const std::size_t n = std::size_t(image.width) * image.height;
  if (n == 0) return;
  std::vector<Rgb> px(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) px[i][c] = std::clamp(image.rgb[3 * i + c] / 255.0 * f.brightness, 0.0, 1.0);
  double mean_grey = 0;
  for (const Rgb& p : px) mean_grey += grey(p);
  mean_grey /= double(n);
  for (Rgb& p : px) {
    for (double& v : p) v = std::clamp(mean_grey + f.contrast * (v - mean_grey), 0.0, 1.0);
    const double g = grey(p);
    for (double& v : p) v = std::clamp(g + f.saturation * (v - g), 0.0, 1.0);
    if (f.hue != 0) p = rotate_hue(p, f.hue);
  }
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) image.rgb[3 * i + c] = std::uint8_t(std::lround(std::clamp(px[i][c], 0.0, 1.0) * 255));
}

}  // namespace trafficloc::train
