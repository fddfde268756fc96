#pragma once
// Projection of world points into a pinhole camera (OpenCV frame, T_cam_world, pixel (0,0) at
// the centre of the top-left pixel) and visibility against a depth map.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc {

struct ProjectedPoint {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // (u, v); meaningless when depth <= 0
  double depth = 0;                                 // z in the camera frame (m)
  bool in_frustum = false;  // near <= depth <= far and the pixel lies inside the image
};

struct ProjectionOptions {
  double near = 0.1;   // m
  double far = 1e9;    // m
};

// True when the pixel lies inside the image: u in [-0.5, width - 0.5), v likewise.
bool inside_image(const Eigen::Vector2d& pixel, const Intrinsics& K);

ProjectedPoint project_point(const Eigen::Vector3d& x_world, const Intrinsics& K,
                             const Pose& T_cam_world, const ProjectionOptions& options = {});

// Throws trafficloc::Error when K is not valid.
std::vector<ProjectedPoint> project_points(const std::vector<Eigen::Vector3f>& x_world,
                                           const Intrinsics& K, const Pose& T_cam_world,
                                           const ProjectionOptions& options = {});

// A depth map (z in the camera frame, metres), row-major, width x height. Pixels with no
// surface hold 0, a negative value or infinity.
struct DepthMap {
  int width = 0, height = 0;
  std::vector<float> depth;

  float at(int u, int v) const { return depth[static_cast<std::size_t>(v) * width + u]; }
};

enum class DepthTest {
  // Not hidden: depth <= depth_map + margin (the authors' code); pixels with no surface do not
  // occlude.
  not_occluded,
  // On the seen surface: |depth - depth_map| <= margin; also rejects map points in front of the
  // surface (objects in the map that the image does not show); no surface, not visible.
  on_surface,
};

// A point is visible when it is in the frustum and passes the depth test at its nearest pixel.
// Throws trafficloc::Error when the map's size differs from K's image.
std::vector<std::uint8_t> visible_in_depth_map(const std::vector<ProjectedPoint>& projected,
                                               const Intrinsics& K, const DepthMap& depth_map,
                                               double margin = 3.0,
                                               DepthTest test = DepthTest::not_occluded);

}  // namespace trafficloc
