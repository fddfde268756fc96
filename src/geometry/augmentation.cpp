#include "trafficloc/geometry/augmentation.hpp"

#include <cmath>
#include <random>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

Pose random_point_augmentation(const PointAugmentationOptions& options, std::uint64_t seed) {
  TL_CHECK(options.max_rotation >= 0 && options.max_shift >= 0,
           "random_point_augmentation: negative range");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, options.max_rotation);
  std::uniform_real_distribution<double> shift(-options.max_shift, options.max_shift);
  Pose T;
  T.R = Eigen::AngleAxisd(options.max_rotation > 0 ? angle(rng) : 0.0, Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
  const double dx = options.max_shift > 0 ? shift(rng) : 0.0;
  const double dy = options.max_shift > 0 ? shift(rng) : 0.0;
  T.t = {dx, dy, 0.0};
  return T;
}

void transform_points(std::vector<Eigen::Vector3f>& points, const Pose& T) {
  const Eigen::Matrix3f R = T.R.cast<float>();
  const Eigen::Vector3f t = T.t.cast<float>();
  for (auto& p : points) p = R * p + t;
}

Pose pose_in_augmented_frame(const Pose& T_cam_old, const Pose& T_new_old) {
  return T_cam_old * T_new_old.inverse();
}

Intrinsics crop_intrinsics(const Intrinsics& K, int x0, int y0, int width, int height) {
  TL_CHECK(width > 0 && height > 0, "crop_intrinsics: empty window " << width << "x" << height);
  return {K.fx, K.fy, K.cx - x0, K.cy - y0, width, height};
}

Intrinsics resize_intrinsics(const Intrinsics& K, int width, int height) {
  TL_CHECK(K.valid() && width > 0 && height > 0,
           "resize_intrinsics: invalid size " << width << "x" << height);
  const double sx = double(width) / K.width, sy = double(height) / K.height;
  return {K.fx * sx, K.fy * sy, (K.cx + 0.5) * sx - 0.5, (K.cy + 0.5) * sy - 0.5, width, height};
}

CentreCrop random_centre_crop(const Intrinsics& K, const CentreCropOptions& options,
                              std::uint64_t seed) {
  TL_CHECK(K.valid(), "random_centre_crop: invalid intrinsics");
  TL_CHECK(options.min_scale > 0 && options.min_scale <= options.max_scale &&
               options.max_scale <= 1.0,
           "random_centre_crop: scales must satisfy 0 < min <= max <= 1, got "
               << options.min_scale << ", " << options.max_scale);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> scale(options.min_scale, options.max_scale);
  const double s = options.min_scale == options.max_scale ? options.min_scale : scale(rng);
  CentreCrop crop;
  crop.width = std::max(1, static_cast<int>(std::lround(K.width * s)));
  crop.height = std::max(1, static_cast<int>(std::lround(K.height * s)));
  crop.x0 = (K.width - crop.width) / 2;
  crop.y0 = (K.height - crop.height) / 2;
  crop.K_crop = crop_intrinsics(K, crop.x0, crop.y0, crop.width, crop.height);
  crop.K_resized = resize_intrinsics(crop.K_crop, K.width, K.height);
  return crop;
}

}  // namespace trafficloc
