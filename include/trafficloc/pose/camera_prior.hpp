#pragma once
// What a roadside traffic camera can be: it hangs upright on a pole or gantry, looks down at
// the road and is a few metres above the ground. A pose outside these ranges (rolled, looking
// at the sky, underground) is rejected inside RANSAC before it is scored, and in the final
// choice. World frame z up, camera frame OpenCV (docs/conventions.md).
#include <string>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/ground_height.hpp"

namespace trafficloc {

struct CameraPrior {
  bool enabled = true;
  double max_roll_deg = 5;   // about the optical axis, from upright
  double min_pitch_deg = 0;  // optical axis below the horizon (positive: looking down)
  double max_pitch_deg = 75;
  double min_height = 2;  // metres above the map's ground under the camera
  double max_height = 30;
};

// Throws trafficloc::Error (one line naming the value) for non-finite or inverted ranges, a
// roll limit outside [0, 180] or pitches outside [-90, 90].
void check_camera_prior(const CameraPrior& prior);

struct CameraAttitude {
  double roll_deg = 0;     // 0 upright, +-180 upside down
  double pitch_deg = 0;    // positive: the optical axis below the horizon
  double heading_deg = 0;  // of the optical axis about z, 0 = +x, counter-clockwise, in (-180, 180]
};
CameraAttitude camera_attitude(const Pose& T_cam_world);

// Empty when T_cam_world satisfies the prior (or it is disabled), else why not. The height is
// checked when `ground` knows the ground under the camera; a camera outside the map is left to
// the map check of the localizer.
std::string camera_prior_violation(const CameraPrior& prior, const Pose& T_cam_world,
                                   const GroundHeight* ground = nullptr);

}  // namespace trafficloc
