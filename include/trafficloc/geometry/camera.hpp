#pragma once
// Pinhole camera model and rigid poses, in the project's conventions (docs/conventions.md):
// world frame right-handed z up; camera frame OpenCV (x right, y down, z forward);
// T_cam_world maps world points into the camera, x_c = R x_w + t; camera centre C = -R^T t;
// pixel (0,0) is the centre of the top-left pixel.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace trafficloc {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels of the image they belong to
  int width = 0, height = 0;

  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
  // Intrinsics of the same camera after resizing the image by `s` (pixel centres stay aligned).
  Intrinsics scaled(double s) const {
    return {fx * s, fy * s, (cx + 0.5) * s - 0.5, (cy + 0.5) * s - 0.5,
            static_cast<int>(width * s + 0.5), static_cast<int>(height * s + 0.5)};
  }
  // A camera of width x height with horizontal field of view hfov (radians), centred.
  static Intrinsics from_hfov(int width, int height, double hfov) {
    const double f = 0.5 * width / std::tan(0.5 * hfov);
    return {f, f, 0.5 * (width - 1), 0.5 * (height - 1), width, height};
  }
  bool valid() const { return fx > 0 && fy > 0 && width > 0 && height > 0; }
};

// A rigid transform T_a_b: maps points in frame b to frame a, x_a = R x_b + t.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return R * x + t; }
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.t + t}; }
  Pose inverse() const { return {R.transpose(), -R.transpose() * t}; }
  // For T_cam_world: the camera centre in the world.
  Eigen::Vector3d centre() const { return -R.transpose() * t; }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = R;
    m.topRightCorner<3, 1>() = t;
    return m;
  }
  static Pose from_matrix(const Eigen::Matrix4d& m) {
    return {m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>()};
  }
};

}  // namespace trafficloc
