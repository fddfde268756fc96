#include "trafficloc/train/camera_augmentation.hpp"

#include <random>

#include "trafficloc/core/error.hpp"

namespace trafficloc::train {

CameraEffects random_camera_effects(const CameraAugmentationOptions& o, std::uint64_t seed) {
  TL_CHECK(o.probability >= 0 && o.probability <= 1,
           "camera augmentation: probability must be in [0, 1], got " << o.probability);
  TL_CHECK(0 <= o.blur_min && o.blur_min <= o.blur_max && 0 <= o.noise_min && o.noise_min <= o.noise_max &&
               1 <= o.jpeg_min && o.jpeg_min <= o.jpeg_max && o.jpeg_max <= 100,
           "camera augmentation: each range must be ordered and non-negative (JPEG quality within 1-100)");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  CameraEffects e;
  // Every draw happens whether or not the effect is taken, so that one effect's choice does not
  // shift the others' strengths.
  const bool blur = u(rng) < o.probability, noise = u(rng) < o.probability, jpeg = u(rng) < o.probability;
  const double b = std::uniform_real_distribution<double>(o.blur_min, o.blur_max)(rng);
  const double n = std::uniform_real_distribution<double>(o.noise_min, o.noise_max)(rng);
  const int q = std::uniform_int_distribution<int>(o.jpeg_min, o.jpeg_max)(rng);
  if (blur) e.blur_sigma = b;
  if (noise) e.noise_sigma = n;
  if (jpeg) e.jpeg_quality = q;
  return e;
}

}  // namespace trafficloc::train
