#include "absolute_pose_estimator.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>  // after Eigen

#include "trafficloc/pose/p3p.hpp"
#include "trafficloc/pose/refine.hpp"

namespace trafficloc::detail {
namespace {

cv::Mat camera_matrix(const Intrinsics& K) {
  return (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
}

void to_cv(const Pose& pose, cv::Mat& rvec, cv::Mat& tvec) {
  cv::Mat R;
  cv::eigen2cv(pose.R, R);
  cv::Rodrigues(R, rvec);
  tvec = (cv::Mat_<double>(3, 1) << pose.t.x(), pose.t.y(), pose.t.z());
}

Pose from_cv(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Pose pose;
  cv::cv2eigen(R, pose.R);
  pose.t = {tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)};
  return pose;
}

void gather(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
            const std::vector<std::uint32_t>& subset, std::vector<cv::Point2d>& img,
            std::vector<cv::Point3d>& obj) {
  img.clear();
  obj.clear();
  for (auto i : subset) {
    img.emplace_back(pixels[i].x(), pixels[i].y());
    obj.emplace_back(points[i].x(), points[i].y(), points[i].z());
  }
}

}  // namespace

AbsolutePoseEstimator::AbsolutePoseEstimator(const std::vector<Eigen::Vector2d>& pixels,
                                             const std::vector<Eigen::Vector3d>& points,
                                             const Intrinsics& K, double threshold_px)
    : pixels_(pixels), points_(points), K_(K), threshold2_(threshold_px * threshold_px) {
  bearings_.reserve(pixels.size());
  for (const auto& p : pixels)
    bearings_.emplace_back((p.x() - K.cx) / K.fx, (p.y() - K.cy) / K.fy, 1.0);
}

void AbsolutePoseEstimator::minimal_solve(const std::uint32_t* sample,
                                          std::vector<Pose>& models) const {
  const Eigen::Vector3d b[3] = {bearings_[sample[0]], bearings_[sample[1]], bearings_[sample[2]]};
  const Eigen::Vector3d X[3] = {points_[sample[0]], points_[sample[1]], points_[sample[2]]};
  solve_p3p(b, X, models);
}

double AbsolutePoseEstimator::score(const Pose& model, std::size_t& inlier_count) const {
  double total = 0;
  std::size_t count = 0;
  const Eigen::Matrix3d& R = model.R;
  const Eigen::Vector3d& t = model.t;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3d x = R * points_[i] + t;
    double e2 = threshold2_;
    if (x.z() > 0) {
      const double du = K_.fx * x.x() / x.z() + K_.cx - pixels_[i].x();
      const double dv = K_.fy * x.y() / x.z() + K_.cy - pixels_[i].y();
      e2 = du * du + dv * dv;
    }
    if (e2 < threshold2_) {
      ++count;
      total += e2;
    } else {
      total += threshold2_;
    }
  }
  inlier_count = count;
  return total;
}

std::vector<std::uint32_t> AbsolutePoseEstimator::inliers(const Pose& model) const {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3d x = model.R * points_[i] + model.t;
    if (x.z() <= 0) continue;
    const double du = K_.fx * x.x() / x.z() + K_.cx - pixels_[i].x();
    const double dv = K_.fy * x.y() / x.z() + K_.cy - pixels_[i].y();
    if (du * du + dv * dv < threshold2_) out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

void AbsolutePoseEstimator::local_optimise(Pose& model) const {
  // Levenberg-Marquardt from the minimal model on its inliers, re-selecting them once: cheap
  // enough to run on every new best model.
  for (int round = 0; round < 2; ++round) {
    const auto in = inliers(model);
    if (in.size() < 6) return;
    const RefineResult r = refine_pose_lm(pixels_, points_, in, K_, model, {.max_iterations = 10});
    std::size_t a = 0, b = 0;
    if (!(score(r.T_cam_world, a) < score(model, b))) return;
    model = r.T_cam_world;
  }
}

void refine_lm_opencv(const std::vector<Eigen::Vector2d>& pixels,
                      const std::vector<Eigen::Vector3d>& points,
                      const std::vector<std::uint32_t>& subset, const Intrinsics& K, Pose& pose) {
  if (subset.size() < 4) return;
  std::vector<cv::Point2d> img;
  std::vector<cv::Point3d> obj;
  gather(pixels, points, subset, img, obj);
  cv::Mat rvec, tvec;
  to_cv(pose, rvec, tvec);
  try {
    cv::solvePnPRefineLM(obj, img, camera_matrix(K), cv::noArray(), rvec, tvec);
  } catch (const cv::Exception&) {
    return;
  }
  Pose p = from_cv(rvec, tvec);
  if (p.R.allFinite() && p.t.allFinite()) pose = p;
}

}  // namespace trafficloc::detail
