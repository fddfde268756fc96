#pragma once
// The camera capture protocol of an intersection (the paper's Carla Intersection numbers by
// default): a grid of positions around the centre x heights x yaws x pitches, per split.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/sim/intersection_scene.hpp"

namespace trafficloc::sim {

enum class Split { train, test, test_hard };
const char* split_name(Split s);
Split split_from_name(const std::string& name);  // throws trafficloc::Error if unknown

struct SplitProtocol {
  int grid = 4;                 // grid x grid positions
  double spacing = 6.0;         // m between neighbouring positions, centred on the junction
  std::vector<double> heights;  // m above the road
  int yaws = 8;                 // equally spaced, starting at yaw_offset_deg
  double yaw_offset_deg = 0.0;
  std::vector<double> pitches_deg;  // downwards
  std::size_t count() const { return std::size_t(grid) * grid * heights.size() * yaws * pitches_deg.size(); }
};

struct CaptureProtocol {
  // Train positions at +-3 and +-9 m, test positions at 0 and +-6 m: interleaved, never equal.
  SplitProtocol train{4, 6.0, {6.0, 7.0, 8.0}, 8, 0.0, {15.0, 30.0}};
  SplitProtocol test{3, 6.0, {6.5, 7.5}, 8, 0.0, {15.0, 30.0}};
  SplitProtocol test_hard{3, 6.0, {6.5, 7.5}, 8, 0.0, {20.0, 25.0}};
  const SplitProtocol& of(Split s) const;
};

struct CameraView {
  Split split = Split::train;
  int index = 0;               // within the split
  int capture_group = 0;       // views taken at the same moment (same position and height)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // camera centre in the world
  Eigen::Vector2d grid_position = Eigen::Vector2d::Zero();  // nominal grid point
  double height = 0, yaw_deg = 0, pitch_deg = 0;
  Pose T_cam_world;
};

// T_cam_world of a camera at `centre` looking along `yaw` (about z, 0 = +x, counter-clockwise)
// and pitched down by `pitch` (radians), with no roll.
Pose camera_pose(const Eigen::Vector3d& centre, double yaw, double pitch);

// The views of one split. A grid point that falls inside or within 2.5 m of a building (or
// another object taller than the camera) moves to the nearest clear spot, so that no camera
// looks out of a wall.
std::vector<CameraView> capture_views(const SplitProtocol& protocol, Split split,
                                      const IntersectionScene* scene = nullptr);

}  // namespace trafficloc::sim
