#include "trafficloc/pose/camera_prior.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;
}

void check_camera_prior(const CameraPrior& p) {
  auto finite = [](double v) { return std::isfinite(v); };
  TL_CHECK(finite(p.max_roll_deg) && p.max_roll_deg >= 0 && p.max_roll_deg <= 180,
           "camera prior: the roll limit must be in [0, 180] deg, got " << p.max_roll_deg);
  TL_CHECK(finite(p.min_pitch_deg) && finite(p.max_pitch_deg) && p.min_pitch_deg >= -90 && p.max_pitch_deg <= 90 &&
               p.min_pitch_deg <= p.max_pitch_deg,
           "camera prior: the pitch range must lie in [-90, 90] deg with min <= max, got " << p.min_pitch_deg << " to "
                                                                                           << p.max_pitch_deg);
  TL_CHECK(finite(p.min_height) && finite(p.max_height) && p.min_height <= p.max_height,
           "camera prior: the height range must be finite with min <= max, got " << p.min_height << " to "
                                                                                 << p.max_height << " m");
}

CameraAttitude camera_attitude(const Pose& T) {
  // Rows of R are the camera's axes in the world: x right, y down, z forward.
  const Eigen::Vector3d x = T.R.row(0), y = T.R.row(1), z = T.R.row(2);
  CameraAttitude a;
  a.pitch_deg = std::asin(std::clamp(-z.z(), -1.0, 1.0)) * kDeg;
  // Upright: x horizontal and y pointing down; a positive roll turns x down (clockwise as the
  // camera sees it).
  a.roll_deg = std::atan2(-x.z(), -y.z()) * kDeg;
  a.heading_deg = std::atan2(z.y(), z.x()) * kDeg;
  return a;
}

std::string camera_prior_violation(const CameraPrior& p, const Pose& T, const GroundHeight* ground) {
  if (!p.enabled) return {};
  const CameraAttitude a = camera_attitude(T);
  // Most calls come from RANSAC and pass: the message is only built for a violation.
  auto message = [](auto&&... parts) {
    std::ostringstream why;
    why.precision(3);
    (why << ... << parts);
    return why.str();
  };
  if (!(std::abs(a.roll_deg) <= p.max_roll_deg))
    return message("rolled ", a.roll_deg, " deg (the prior allows ", p.max_roll_deg, ")");
  if (!(a.pitch_deg >= p.min_pitch_deg && a.pitch_deg <= p.max_pitch_deg))
    return message("pitched ", a.pitch_deg, " deg down (the prior allows ", p.min_pitch_deg, " to ", p.max_pitch_deg,
                   ")");
  if (ground) {
    const Eigen::Vector3d c = -T.R.transpose() * T.t;
    if (const auto g = ground->at(c.x(), c.y()); g) {
      const double h = c.z() - *g;
      if (!(h >= p.min_height && h <= p.max_height))
        return message(h, " m above the ground (the prior allows ", p.min_height, " to ", p.max_height, ")");
    }
  }
  return {};
}

}  // namespace trafficloc
