#pragma once
// Colour jitter of training images (the authors' ColorJitter(0.2, 0.2, 0.2, 0.1)): brightness,
// contrast and saturation factors drawn from U[1 - s, 1 + s], a hue shift from U[-h, h] of the
// full circle, applied in that order. Every renderer and real camera differs in exposure and
// white balance; the frozen backbone must not learn one generator's colours.
#include <cstdint>

#include "trafficloc/io/image.hpp"

namespace trafficloc::train {

struct ColourJitterOptions {
  double brightness = 0.2;
  double contrast = 0.2;
  double saturation = 0.2;
  double hue = 0.1;  // fraction of the hue circle, at most 0.5
};

struct ColourJitterFactors {
  double brightness = 1, contrast = 1, saturation = 1;
  double hue = 0;  // fraction of the hue circle
};

// Throws trafficloc::Error for negative strengths, brightness / contrast / saturation above 1
// (a factor below 0) or hue above 0.5.
ColourJitterFactors random_colour_jitter(const ColourJitterOptions& options, std::uint64_t seed);

// brightness: x f; contrast: blend with the image's mean grey (0.299 R + 0.587 G + 0.114 B);
// saturation: blend with each pixel's grey; hue: rotate H in HSV. Values clamp to [0, 255].
void apply_colour_jitter(RgbImage& image, const ColourJitterFactors& factors);

}  // namespace trafficloc::train
