#include "trafficloc/pose/pose_estimate.hpp"

namespace trafficloc {

const char* to_string(PoseStatus status) {
  switch (status) {
    case PoseStatus::ok: return "ok";
    case PoseStatus::too_few_matches: return "too_few_matches";
    case PoseStatus::degenerate: return "degenerate";
    case PoseStatus::no_consensus: return "no_consensus";
  }
  return "unknown";
}

void finalise_pose_fields(PoseEstimate& e) {
  e.centre = e.T_cam_world.centre();
  e.q_cam_world = Eigen::Quaterniond(e.T_cam_world.R).normalized();
  e.focal = e.K.fx;
}

}  // namespace trafficloc
