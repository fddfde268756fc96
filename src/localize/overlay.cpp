#include "trafficloc/localize/overlay.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "trafficloc/geometry/projection.hpp"

namespace trafficloc::localize {

namespace {
// Near red, far blue (a short rainbow), depth in metres over [2, 80].
cv::Scalar depth_colour(double depth) {
  const double t = std::clamp((depth - 2.0) / 78.0, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4 * t - 0.5), 0.0, 1.0), g = std::clamp(1.5 - std::abs(4 * t - 1.5), 0.0, 1.0),
               b = std::clamp(1.5 - std::abs(4 * t - 2.5), 0.0, 1.0) + std::clamp(1.5 - std::abs(4 * t - 3.5), 0.0, 1.0) * 0.5;
  return cv::Scalar(255 * r, 255 * g, 255 * std::min(1.0, b));  // the canvas is RGB
}
}  // namespace

RgbImage overlay_picture(const RgbImage& image, const PointCloud& map, const Localization& result) {
  const int w = image.width, h = image.height;
  cv::Mat canvas(2 * h, w, CV_8UC3);
  const cv::Mat src(h, w, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat top = canvas(cv::Rect(0, 0, w, h)), bottom = canvas(cv::Rect(0, h, w, h));
  src.copyTo(top);
  src.copyTo(bottom);
  top *= 0.5;  // dim the image under the projected map
  const int radius = std::max(1, w / 512);
  if (result.ok) {
    const Intrinsics& K = result.pose.K;
    const auto projected = project_points(map.xyz, K, result.pose.T_cam_world);
    // Far points first so near ones stay on top; thin to about 60k drawn points.
    std::vector<std::size_t> idx;
    const std::size_t step = std::max<std::size_t>(1, map.xyz.size() / 60000);
    for (std::size_t i = 0; i < projected.size(); i += step)
      if (projected[i].in_frustum) idx.push_back(i);
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return projected[a].depth > projected[b].depth; });
    for (std::size_t i : idx)
      cv::circle(top, cv::Point(int(std::lround(projected[i].pixel.x())), int(std::lround(projected[i].pixel.y()))), radius,
                 depth_colour(projected[i].depth), cv::FILLED);
  }
  const auto& m = result.matches_all;
  for (std::size_t i = 0; i < m.pixels.size(); ++i) {
    const cv::Point p(int(std::lround(m.pixels[i].x())), int(std::lround(m.pixels[i].y())));
    if (result.inlier[i] && result.ok) {
      const ProjectedPoint q = project_point(m.points[i], result.pose.K, result.pose.T_cam_world);
      cv::line(bottom, p, cv::Point(int(std::lround(q.pixel.x())), int(std::lround(q.pixel.y()))), cv::Scalar(255, 255, 0), 1);
      cv::circle(bottom, p, radius + 1, cv::Scalar(0, 230, 0), cv::FILLED);
    } else {
      cv::circle(bottom, p, radius, cv::Scalar(230, 0, 0), cv::FILLED);
    }
  }
  const std::string label = "verdict: " + result.verdict + "   inliers " + std::to_string(result.pose.inlier_count()) + " / " +
                            std::to_string(m.pixels.size());
  cv::putText(bottom, label, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  RgbImage out(w, 2 * h);
  std::copy(canvas.data, canvas.data + out.rgb.size(), out.rgb.begin());
  return out;
}

}  // namespace trafficloc::localize
