#pragma once
// The paper's evaluation (Sec. 5.2): rotation and translation errors, registration recall and
// accuracy buckets over a split.
#include <optional>
#include <string>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc {

struct PoseErrors {
  // Paper: sum of |Euler angles| of R_gt^-1 R_pred (x-y-z extrinsic: R = Rz Ry Rx), degrees.
  double rre_euler_deg = 0;
  double rre_geodesic_deg = 0;  // angle of R_gt^-1 R_pred, degrees
  double rte_m = 0;             // paper: |t_gt - t_pred| (T_cam_world translations)
  double centre_error_m = 0;    // distance between the camera centres
};

// Both poses are T_cam_world.
PoseErrors pose_errors(const Pose& gt, const Pose& pred);

// (x, y, z) Euler angles (radians) of R = Rz(z) Ry(y) Rx(x).
Eigen::Vector3d euler_xyz(const Eigen::Matrix3d& R);

struct RecallThresholds {
  double max_rre_deg = 10.0;  // on rre_euler_deg
  double max_rte_m = 5.0;     // on rte_m
};

struct AccuracyBucket {
  double max_rre_deg, max_rte_m;
};
// The buckets reported: 1 deg / 0.1 m, 2 deg / 0.25 m, 5 deg / 1 m.
std::vector<AccuracyBucket> default_accuracy_buckets();

// The median of the values (the mean of the two middle ones for an even count); NaN for none.
double median_of(std::vector<double> values);

struct ErrorSummary {
  double median = 0, mean = 0;
};

struct SplitSummary {
  std::string split;
  int images = 0;    // evaluated images
  int failures = 0;  // images with no pose (they count as not registered)
  double registration_recall = 0;  // fraction of images with RRE and RTE under the thresholds
  // Over the images with a pose.
  ErrorSummary rre_euler_deg, rre_geodesic_deg, rte_m, centre_error_m;
  std::vector<AccuracyBucket> buckets;
  std::vector<double> bucket_fraction;  // fraction of all images within each bucket
  RecallThresholds thresholds;
};

// One entry per image: the errors, or nullopt when the solver failed.
SplitSummary summarise_split(const std::string& split,
                             const std::vector<std::optional<PoseErrors>>& errors,
                             const RecallThresholds& thresholds = {},
                             const std::vector<AccuracyBucket>& buckets =
                                 default_accuracy_buckets());

}  // namespace trafficloc
