#pragma once
// Training augmentation: a random rotation about z and xy shift of the points (with the pose
// change that keeps the image consistent), and a random centre crop of the image with the
// matching intrinsics (a crop resized back to the input size acts as a longer focal length).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc {

struct PointAugmentationOptions {
  double max_rotation = 2 * 3.14159265358979323846;  // rad; angle ~ U[0, max_rotation)
  double max_shift = 0.1;                             // shift x, y ~ U[-max_shift, max_shift]
};

// T_new_old: new points are x_new = R_z(angle) x_old + (dx, dy, 0).
Pose random_point_augmentation(const PointAugmentationOptions& options, std::uint64_t seed);

// Applies T to every point in place.
void transform_points(std::vector<Eigen::Vector3f>& points, const Pose& T);

// The camera pose in the augmented frame, so that projections do not change:
// T_cam_new = T_cam_old * T_new_old^-1.
Pose pose_in_augmented_frame(const Pose& T_cam_old, const Pose& T_new_old);

// Intrinsics of the window [x0, x0 + width) x [y0, y0 + height) of the image.
Intrinsics crop_intrinsics(const Intrinsics& K, int x0, int y0, int width, int height);

// Intrinsics after resizing the image to width x height (pixel centres aligned as OpenCV's
// resize does: u' = (u + 0.5) * width / K.width - 0.5).
Intrinsics resize_intrinsics(const Intrinsics& K, int width, int height);

struct CentreCropOptions {
  double min_scale = 0.6;  // crop side / image side, drawn from U[min_scale, max_scale]
  double max_scale = 1.0;
};

struct CentreCrop {
  int x0 = 0, y0 = 0, width = 0, height = 0;  // the window in the input image
  Intrinsics K_crop;     // intrinsics of the cropped window
  Intrinsics K_resized;  // after resizing the window back to the input image size
};

// A window of the same aspect ratio centred on the image. Throws trafficloc::Error for
// invalid K or scales outside (0, 1].
CentreCrop random_centre_crop(const Intrinsics& K, const CentreCropOptions& options,
                              std::uint64_t seed);

}  // namespace trafficloc
