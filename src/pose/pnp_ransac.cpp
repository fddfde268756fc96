#include "trafficloc/pose/pnp_ransac.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>  // after Eigen

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "absolute_pose_estimator.hpp"
#include "match_checks.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/pose/ransac.hpp"

namespace trafficloc {
namespace {

bool opencv_epnp_ransac(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
                        const Intrinsics& K, const PnpOptions& options, Pose& pose) {
  std::vector<cv::Point2d> img;
  std::vector<cv::Point3d> obj;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    img.emplace_back(pixels[i].x(), pixels[i].y());
    obj.emplace_back(points[i].x(), points[i].y(), points[i].z());
  }
  const cv::Mat Kcv = (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  cv::theRNG().state = options.seed ? options.seed : 0x12345678u;  // OpenCV's sampler
  bool ok = false;
  try {
    ok = cv::solvePnPRansac(obj, img, Kcv, cv::noArray(), rvec, tvec, false, options.max_iterations,
                            float(options.reprojection_threshold), options.confidence, inliers, cv::SOLVEPNP_EPNP);
  } catch (const cv::Exception&) {
    return false;
  }
  if (!ok || rvec.empty()) return false;
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  cv::cv2eigen(R, pose.R);
  pose.t = {tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)};
  return pose.R.allFinite() && pose.t.allFinite();
}

}  // namespace

std::vector<double> reprojection_errors(const std::vector<Eigen::Vector2d>& pixels,
                                        const std::vector<Eigen::Vector3d>& points, const Intrinsics& K,
                                        const Pose& T_cam_world) {
  TL_CHECK(pixels.size() == points.size(),
           "reprojection_errors: " << pixels.size() << " pixels for " << points.size() << " points");
  std::vector<double> e(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d x = T_cam_world * points[i];
    if (!(x.z() > 0)) {
      e[i] = std::numeric_limits<double>::infinity();
      continue;
    }
    e[i] = std::hypot(K.fx * x.x() / x.z() + K.cx - pixels[i].x(), K.fy * x.y() / x.z() + K.cy - pixels[i].y());
  }
  return e;
}

ReprojectionStats reprojection_stats(const std::vector<double>& errors, const std::vector<std::uint32_t>& subset) {
  ReprojectionStats s;
  if (subset.empty()) return s;
  std::vector<double> v;
  v.reserve(subset.size());
  double sum = 0, sum2 = 0;
  for (auto i : subset) {
    v.push_back(errors[i]);
    sum += errors[i];
    sum2 += errors[i] * errors[i];
  }
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  s.median = v[v.size() / 2];
  if (v.size() % 2 == 0) {
    s.median = 0.5 * (s.median + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2)));
  }
  s.mean = sum / double(v.size());
  s.rms = std::sqrt(sum2 / double(v.size()));
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

PoseEstimate estimate_pose(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
                           const Intrinsics& K, const PnpOptions& options, std::span<const float> quality) {
  const auto t0 = std::chrono::steady_clock::now();
  detail::check_matches(pixels, points, K, "estimate_pose");
  TL_CHECK(quality.empty() || quality.size() == pixels.size(),
           "estimate_pose: " << quality.size() << " match qualities for " << pixels.size() << " matches");
  TL_CHECK(std::all_of(quality.begin(), quality.end(), [](float q) { return std::isfinite(q); }),
           "estimate_pose: a match quality is not finite");
  TL_CHECK(options.reprojection_threshold > 0 && options.max_iterations > 0 && options.confidence > 0 &&
               options.confidence < 1,
           "estimate_pose: threshold and iterations must be positive and confidence in (0, 1)");
  PoseEstimate out;
  out.K = K;
  auto finish = [&](PoseStatus status, std::string reason) {
    out.status = status;
    out.reason = std::move(reason);
    finalise_pose_fields(out);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  if (pixels.size() < 4)
    return finish(PoseStatus::too_few_matches, std::to_string(pixels.size()) + " matches; a pose needs at least 4");
  if (auto why = detail::degeneracy(points, nullptr); !why.empty()) return finish(PoseStatus::degenerate, why);

  detail::AbsolutePoseEstimator estimator(pixels, points, K, options.reprojection_threshold, options.admissible);
  Pose pose;
  if (options.estimator == PnpEstimator::lo_ransac) {
    RansacOptions ro;
    ro.max_iterations = options.max_iterations;
    ro.confidence = options.confidence;
    ro.seed = options.seed;
    std::vector<std::uint32_t> order;
    if (!quality.empty()) {
      order.resize(quality.size());
      std::iota(order.begin(), order.end(), 0u);
      // Stable: equal qualities keep the match order, so the result is reproducible.
      std::stable_sort(order.begin(), order.end(),
                       [&](std::uint32_t a, std::uint32_t b) { return quality[a] > quality[b]; });
      ro.prosac_order = order;
    }
    const auto r = ransac(estimator, ro);
    out.ransac_iterations = r.iterations;
    if (!r.found) return finish(PoseStatus::no_consensus, "RANSAC found no pose");
    pose = r.model;
  } else {
    out.ransac_iterations = options.max_iterations;  // OpenCV does not report its count
    if (!opencv_epnp_ransac(pixels, points, K, options, pose))
      return finish(PoseStatus::no_consensus, "solvePnPRansac (EPnP) found no pose");
  }

  // LM to convergence on the inliers, then re-select them; repeat while the set changes. A round
  // is kept when it lowers the MSAC score, even if it keeps a few fewer inliers.
  if (options.refine) estimator.polish(pose, 10);
  PoseEstimate judged = estimator.estimate(pose, options.min_inliers);
  judged.ransac_iterations = out.ransac_iterations;
  judged.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return judged;
}

}  // namespace trafficloc
