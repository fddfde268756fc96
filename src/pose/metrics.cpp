#include "trafficloc/pose/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace trafficloc {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

ErrorSummary summarise(std::vector<double> v) {
  ErrorSummary s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(v.size());
  s.median = median_of(std::move(v));
  return s;
}

}  // namespace

double median_of(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Eigen::Vector3d euler_xyz(const Eigen::Matrix3d& R) {
  // R = Rz(c) Ry(b) Rx(a): R(2,0) = -sin b, R(2,1) = cos b sin a, R(1,0) = cos b sin c.
  const double sb = std::clamp(-R(2, 0), -1.0, 1.0);
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(R(2, 1), R(2, 2));
    c = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: only a -/+ c is defined; put it all in a
    c = 0;
    a = std::atan2(-R(1, 2), R(1, 1));
  }
  return {a, b, c};
}

PoseErrors pose_errors(const Pose& gt, const Pose& pred) {
  const Eigen::Matrix3d dR = gt.R.transpose() * pred.R;
  PoseErrors e;
  e.rre_euler_deg = euler_xyz(dR).cwiseAbs().sum() * kRadToDeg;
  e.rre_geodesic_deg =
      std::acos(std::clamp((dR.trace() - 1.0) / 2.0, -1.0, 1.0)) * kRadToDeg;
  e.rte_m = (gt.t - pred.t).norm();
  e.centre_error_m = (gt.centre() - pred.centre()).norm();
  return e;
}

std::vector<AccuracyBucket> default_accuracy_buckets() {
  return {{1.0, 0.1}, {2.0, 0.25}, {5.0, 1.0}};
}

SplitSummary summarise_split(const std::string& split,
                             const std::vector<std::optional<PoseErrors>>& errors,
                             const RecallThresholds& thresholds,
                             const std::vector<AccuracyBucket>& buckets) {
  SplitSummary s;
  s.split = split;
  s.images = static_cast<int>(errors.size());
  s.thresholds = thresholds;
  s.buckets = buckets;
  s.bucket_fraction.assign(buckets.size(), 0.0);
  std::vector<double> euler, geodesic, rte, centre;
  int registered = 0;
  for (const auto& e : errors) {
    if (!e) {
      ++s.failures;
      continue;
    }
    euler.push_back(e->rre_euler_deg);
    geodesic.push_back(e->rre_geodesic_deg);
    rte.push_back(e->rte_m);
    centre.push_back(e->centre_error_m);
    registered += e->rre_euler_deg < thresholds.max_rre_deg && e->rte_m < thresholds.max_rte_m;
    for (std::size_t b = 0; b < buckets.size(); ++b)
      s.bucket_fraction[b] +=
          e->rre_euler_deg < buckets[b].max_rre_deg && e->rte_m < buckets[b].max_rte_m;
  }
  if (s.images > 0) {
    s.registration_recall = double(registered) / s.images;
    for (auto& f : s.bucket_fraction) f /= s.images;
  }
  s.rre_euler_deg = summarise(euler);
  s.rre_geodesic_deg = summarise(geodesic);
  s.rte_m = summarise(rte);
  s.centre_error_m = summarise(centre);
  return s;
}

}  // namespace trafficloc
