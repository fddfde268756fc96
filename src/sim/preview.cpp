#include "trafficloc/sim/preview.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstring>
#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/projection.hpp"

namespace trafficloc::sim {

namespace {

// A blue-green-yellow-red ramp for t in [0, 1].
cv::Scalar ramp(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4 * t - 3), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::abs(4 * t - 2), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::abs(4 * t - 1), 0.0, 1.0);
  return cv::Scalar(255 * r, 255 * g, 255 * b);  // RGB order (images here are RGB)
}

cv::Mat as_mat(const RgbImage& im) {
  return cv::Mat(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.rgb.data())).clone();
}

}  // namespace

RgbImage preview_intersection(const io::Dataset& dataset, const io::IntersectionRecord& rec,
                              const PreviewOptions& options) {
  TL_CHECK(!rec.images.empty(), rec.name << " has no images to preview");
  const PointCloud map = dataset.map(rec);
  const std::size_t n = std::min(options.images, rec.images.size());
  std::vector<cv::Mat> panels;
  for (std::size_t k = 0; k < n; ++k) {
    // Spread the picks over the positions, and vary yaw and pitch between picks (the protocol
    // stores the 16 yaw x pitch images of a spot consecutively).
    const std::size_t i = (k * rec.images.size()) / n + (5 * k) % 16;
    const std::size_t idx = std::min(i, rec.images.size() - 1);
    const auto& im = rec.images[idx];
    cv::Mat panel = as_mat(dataset.image(rec, idx));
    const double s = double(options.panel_width) / panel.cols;
    if (s != 1.0) cv::resize(panel, panel, cv::Size(), s, s, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const auto projected = project_points(map.xyz, im.K, im.T_cam_world);
    std::vector<std::uint8_t> visible;
    if (!im.depth.empty()) {
      visible = visible_in_depth_map(projected, im.K, dataset.depth(rec, idx), options.visibility_margin);
    } else {
      visible.resize(projected.size());
      for (std::size_t p = 0; p < projected.size(); ++p) visible[p] = projected[p].in_frustum;
    }
    // Dots drawn on the shown panel; fewer of them on smaller panels so the image stays visible.
    const std::size_t stride = std::max<std::size_t>(6, std::size_t(8.0 / (s * s)));
    for (std::size_t p = 0; p < projected.size(); p += stride) {
      if (!visible[p]) continue;
      const auto& q = projected[p];
      const cv::Point c(int(std::lround((q.pixel.x() + 0.5) * s - 0.5)), int(std::lround((q.pixel.y() + 0.5) * s - 0.5)));
      if (c.x < 0 || c.y < 0 || c.x >= panel.cols || c.y >= panel.rows) continue;
      const cv::Scalar col = ramp(std::log(std::max(q.depth, 2.0) / 2.0) / std::log(40.0));
      panel.at<cv::Vec3b>(c) = cv::Vec3b(uchar(col[0]), uchar(col[1]), uchar(col[2]));
    }
    char label[96];
    std::snprintf(label, sizeof label, "%s h=%.1f yaw=%.0f pitch=%.0f", im.split.c_str(), im.height, im.yaw_deg,
                  im.pitch_deg);
    cv::putText(panel, label, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(panel, label, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    panels.push_back(panel);
  }
  // Camera panels in a grid of two columns.
  const int cols = n > 1 ? 2 : 1;
  const int rows = int((n + cols - 1) / cols);
  const int pw = panels[0].cols, ph = panels[0].rows;
  const int S = options.top_view_size;
  cv::Mat canvas(std::max(rows * ph, S), cols * pw + S, CV_8UC3, cv::Scalar(30, 30, 30));
  for (std::size_t k = 0; k < panels.size(); ++k)
    panels[k].copyTo(canvas(cv::Rect(int(k % cols) * pw, int(k / cols) * ph, pw, ph)));

  // Top view of the crop: points coloured by height, cameras as dots with their viewing rays.
  cv::Mat top(S, S, CV_8UC3, cv::Scalar(20, 20, 20));
  const Eigen::Vector3f lo = rec.crop_min, hi = rec.crop_max;
  const double scale = S / std::max(double(hi.x() - lo.x()), double(hi.y() - lo.y()));
  auto to_px = [&](double x, double y) {
    return cv::Point(int((x - lo.x()) * scale), int((hi.y() - y) * scale));
  };
  std::vector<std::size_t> order(map.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return map.xyz[a].z() < map.xyz[b].z(); });
  for (std::size_t i : order) {
    const auto& p = map.xyz[i];
    const cv::Point c = to_px(p.x(), p.y());
    if (c.x < 0 || c.y < 0 || c.x >= S || c.y >= S) continue;
    const cv::Scalar col = ramp((p.z() + 0.5) / 20.0);
    top.at<cv::Vec3b>(c) = cv::Vec3b(uchar(col[0]), uchar(col[1]), uchar(col[2]));
  }
  for (const auto& im : rec.images) {
    const Eigen::Vector3d c = im.position;
    const double yaw = im.yaw_deg * M_PI / 180;
    const cv::Point a = to_px(c.x(), c.y());
    const cv::Point b = to_px(c.x() + 4 * std::cos(yaw), c.y() + 4 * std::sin(yaw));
    cv::line(top, a, b, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    cv::circle(top, a, 3, im.split == "train" ? cv::Scalar(255, 60, 60) : cv::Scalar(255, 0, 255), cv::FILLED, cv::LINE_AA);
  }
  cv::putText(top, rec.name + " (" + rec.style + ", " + rec.role + ")", {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  top.copyTo(canvas(cv::Rect(cols * pw, 0, S, S)));

  RgbImage out(canvas.cols, canvas.rows);
  std::memcpy(out.rgb.data(), canvas.data, out.rgb.size());
  return out;
}

}  // namespace trafficloc::sim
