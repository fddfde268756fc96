#include "trafficloc/localize/pose_floor.hpp"

#include <algorithm>

#include "trafficloc/pose/pnp_ransac.hpp"
#include "trafficloc/pose/refine.hpp"

namespace trafficloc::localize {

PoseFloor pose_floor(const Localization& loc, const Pose& T_gt, const Intrinsics& K_gt, double threshold_px) {
  PoseFloor out;
  const std::vector<double> e = reprojection_errors(loc.matches_all.pixels, loc.matches_all.points, K_gt, T_gt);
  std::vector<std::uint32_t> right;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (!(e[i] < threshold_px)) continue;
    right.push_back(std::uint32_t(i));
    if (i < loc.inlier.size() && loc.inlier[i]) ++out.right_inliers;
  }
  out.right_matches = int(right.size());
  out.inliers = int(std::count(loc.inlier.begin(), loc.inlier.end(), std::uint8_t(1)));
  if (right.size() >= 6) {
    const RefineResult r = refine_pose_lm(loc.matches_all.pixels, loc.matches_all.points, right, K_gt, T_gt);
    out.floor = pose_errors(T_gt, r.T_cam_world);
  }
  return out;
}

}  // namespace trafficloc::localize
