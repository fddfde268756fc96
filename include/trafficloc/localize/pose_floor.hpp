#pragma once
// How far the pose back-end is from what its matches allow. With the ground truth known, the
// matches whose pixel lies within the inlier threshold of their point's true projection are
// the right ones; Levenberg-Marquardt on them, from the true pose, is the pose those matches
// support at best (the floor). A localized pose far above its floor loses accuracy in the
// back-end (wrong inliers, a sampler-dependent fixed point); one close to it is limited by the
// matches themselves.
#include <optional>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/pose/metrics.hpp"

namespace trafficloc::localize {

struct PoseFloor {
  int right_matches = 0;            // of the localization's matches, under the true pose
  int right_inliers = 0;            // of the final pose's inliers
  int inliers = 0;                  // of the final pose
  std::optional<PoseErrors> floor;  // the floor pose's errors; nullopt below 6 right matches
};

// loc's matches against the true pose T_gt with the image's true intrinsics K_gt.
PoseFloor pose_floor(const Localization& loc, const Pose& T_gt, const Intrinsics& K_gt, double threshold_px);

}  // namespace trafficloc::localize
