#pragma once
// Minimal absolute pose from three 2D-3D matches (Grunert's P3P, as reviewed by Haralick et
// al., IJCV 1994): the distances to the three points from the quartic in their ratios, then the
// rigid transform between the two triangles. Up to four solutions.
#include <Eigen/Core>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc {

// bearings: directions of the rays in the camera frame (any length, z may be anything but
// zero-length is invalid); points: the matching world points. Appends the poses T_cam_world
// that put all three points in front of the camera on their rays. Returns the number added.
int solve_p3p(const Eigen::Vector3d bearings[3], const Eigen::Vector3d points[3],
              std::vector<Pose>& solutions);

}  // namespace trafficloc
