#include "trafficloc/geometry/gal_masks.hpp"

#include <algorithm>
#include <cmath>

#include "trafficloc/core/error.hpp"

namespace trafficloc {
namespace {

std::int8_t label(double value, double low, double up) {
  if (value < low) return kGalPositive;
  if (value > up) return kGalNegative;
  return kGalIgnored;
}

}  // namespace

GalMasks gal_masks(const PatchGrid& grid, const Intrinsics& K, const Pose& T_cam_world,
                   const std::vector<Eigen::Vector3f>& centres_world, const std::vector<std::int8_t>& visible,
                   const GalThresholds& thresholds) {
  TL_CHECK(K.valid(), "gal_masks: invalid intrinsics");
  TL_CHECK(grid.count() > 0 && grid.stride > 0, "gal_masks: empty patch grid");
  TL_CHECK(thresholds.theta_low <= thresholds.theta_up && thresholds.d_low <= thresholds.d_up,
           "gal_masks: lower thresholds must not exceed upper ones");
  TL_CHECK(thresholds.min_i2p_positives >= 0, "gal_masks: min_i2p_positives must be >= 0");
  TL_CHECK(visible.size() == centres_world.size(),
           "gal_masks: " << visible.size() << " visibility flags for " << centres_world.size() << " centres");
  GalMasks masks;
  masks.patches = grid.count();
  masks.centres = static_cast<int>(centres_world.size());
  masks.i2p.resize(std::size_t(masks.patches) * masks.centres);
  masks.p2i.resize(masks.i2p.size());

  // Work in the camera frame: O is the origin, a patch ray is K^-1 (u, v, 1).
  std::vector<Eigen::Vector3d> centres_cam(centres_world.size());
  for (std::size_t j = 0; j < centres_world.size(); ++j) {
    TL_CHECK(centres_world[j].allFinite(), "gal_masks: centre " << j << " is not finite");
    centres_cam[j] = T_cam_world * centres_world[j].cast<double>();
  }
  for (int i = 0; i < masks.patches; ++i) {
    const Eigen::Vector2d px = grid.centre_pixel(i);
    const Eigen::Vector3d ray =
        Eigen::Vector3d((px.x() - K.cx) / K.fx, (px.y() - K.cy) / K.fy, 1.0).normalized();
    std::int8_t* i2p = &masks.i2p[std::size_t(i) * masks.centres];
    int positives = 0;
    for (int j = 0; j < masks.centres; ++j) {
      const Eigen::Vector3d& p = centres_cam[j];
      const double norm = p.norm();
      const double along = ray.dot(p);
      const double angle =
          norm > 0 ? std::acos(std::clamp(along / norm, -1.0, 1.0)) : 0.0;
      // Distance to the half-line: behind the camera the nearest point of the ray is O.
      const double distance = along > 0 ? (p - along * ray).norm() : norm;
      i2p[j] = label(angle, thresholds.theta_low, thresholds.theta_up);
      if (!visible[j] && i2p[j] == kGalPositive) i2p[j] = kGalIgnored;
      positives += i2p[j] == kGalPositive;
      masks.p2i[std::size_t(j) * masks.patches + i] =
          visible[j] ? label(distance, thresholds.d_low, thresholds.d_up) : std::int8_t(kGalIgnored);
    }
    if (positives < thresholds.min_i2p_positives)
      for (int j = 0; j < masks.centres; ++j)
        if (i2p[j] == kGalNegative) i2p[j] = kGalIgnored;
  }
  return masks;
}

}  // namespace trafficloc
