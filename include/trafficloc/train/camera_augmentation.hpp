#pragma once
// Random camera effects for training images (beyond the paper): each of blur, sensor noise and
// JPEG compression is applied with probability `probability`, at a strength drawn uniformly
// from its range. Real roadside cameras blur, add noise and compress; the generator's clean
// renders do none of it (io/camera_effects.hpp applies them).
#include <cstdint>

#include "trafficloc/io/camera_effects.hpp"

namespace trafficloc::train {

struct CameraAugmentationOptions {
  double probability = 0.5;                 // per effect
  double blur_min = 0.3, blur_max = 1.5;    // Gaussian sigma, pixels
  double noise_min = 1.0, noise_max = 5.0;  // 8-bit levels
  int jpeg_min = 30, jpeg_max = 90;         // quality
};

// Throws trafficloc::Error for a probability outside [0, 1] or an empty or negative range.
CameraEffects random_camera_effects(const CameraAugmentationOptions& options, std::uint64_t seed);

}  // namespace trafficloc::train
