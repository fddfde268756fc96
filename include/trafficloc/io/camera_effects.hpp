#pragma once
// What a real roadside camera does to an image that a clean render does not: optical blur,
// sensor noise and lossy compression. The generator's looks (sim/look.hpp) apply fixed
// effects; training draws random ones (train/camera_augmentation.hpp).
#include <cstdint>

#include "trafficloc/io/image.hpp"

namespace trafficloc {

struct CameraEffects {
  double blur_sigma = 0;   // Gaussian blur, pixels (0: none)
  double noise_sigma = 0;  // additive Gaussian noise per channel, 8-bit levels (0: none)
  int jpeg_quality = 0;    // JPEG round trip at this quality, 1-100 (0: none)
  bool any() const { return blur_sigma > 0 || noise_sigma > 0 || jpeg_quality > 0; }
};

// Blur, then noise (drawn from `seed`, so the same seed gives the same image), then JPEG, in
// the order a camera applies them. Throws trafficloc::Error for negative strengths, a quality
// outside 0-100 or an empty image.
void apply_camera_effects(RgbImage& image, const CameraEffects& effects, std::uint64_t seed);

}  // namespace trafficloc
