#include "trafficloc/pose/opencv_baseline.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>  // after Eigen

#include <chrono>

#include "match_checks.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"

namespace trafficloc {

PoseEstimate estimate_pose_opencv_defaults(const std::vector<Eigen::Vector2d>& pixels,
                                           const std::vector<Eigen::Vector3d>& points,
                                           const Intrinsics& K, std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  detail::check_matches(pixels, points, K, "estimate_pose_opencv_defaults");
  PoseEstimate out;
  out.K = K;
  std::vector<cv::Point2d> img;
  std::vector<cv::Point3d> obj;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    img.emplace_back(pixels[i].x(), pixels[i].y());
    obj.emplace_back(points[i].x(), points[i].y(), points[i].z());
  }
  const cv::Mat Kcv = (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  cv::theRNG().state = seed ? seed : 0x12345678u;
  bool ok = false;
  if (pixels.size() >= 4) {
    try {
      ok = cv::solvePnPRansac(obj, img, Kcv, cv::noArray(), rvec, tvec, false, 100, 8.0f, 0.99,
                              inliers);
    } catch (const cv::Exception& e) {
      out.reason = e.what();
    }
  }
  out.status = ok ? PoseStatus::ok : PoseStatus::no_consensus;
  if (!ok && out.reason.empty()) out.reason = "solvePnPRansac failed";
  if (ok) {
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    cv::cv2eigen(R, out.T_cam_world.R);
    out.T_cam_world.t = {tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)};
    for (int i : inliers) out.inliers.push_back(static_cast<std::uint32_t>(i));
    out.reprojection = reprojection_stats(
        reprojection_errors(pixels, points, K, out.T_cam_world), out.inliers);
  }
  finalise_pose_fields(out);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace trafficloc
