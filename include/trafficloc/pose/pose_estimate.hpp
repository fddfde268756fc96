#pragma once
// The result of a pose solve: the pose and what supports it, or a status saying why it failed.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc {

enum class PoseStatus {
  ok,
  too_few_matches,  // fewer matches than the minimal sample (4)
  degenerate,       // the 3D points are (nearly) collinear or coincident
  no_consensus,     // RANSAC found no model with enough inliers
};
const char* to_string(PoseStatus status);

struct ReprojectionStats {  // pixels, over the inliers
  double mean = 0, median = 0, rms = 0, max = 0;
};

struct PoseEstimate {
  PoseStatus status = PoseStatus::no_consensus;
  std::string reason;  // empty when ok
  Pose T_cam_world;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // camera centre in the world, -R^T t
  Eigen::Quaterniond q_cam_world = Eigen::Quaterniond::Identity();  // R as (w, x, y, z)
  Intrinsics K;                       // the intrinsics used (with the estimated focal if any)
  double focal = 0;                   // K.fx
  std::vector<std::uint32_t> inliers;  // indices into the matches, ascending
  ReprojectionStats reprojection;
  int ransac_iterations = 0;
  double seconds = 0;  // wall time of the solve

  bool ok() const { return status == PoseStatus::ok; }
  std::size_t inlier_count() const { return inliers.size(); }
};

// Fills centre, quaternion and focal from T_cam_world and K.
void finalise_pose_fields(PoseEstimate& estimate);

}  // namespace trafficloc
