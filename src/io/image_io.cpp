#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <mutex>

#include "trafficloc/core/error.hpp"
#include "trafficloc/io/image.hpp"

namespace trafficloc {

namespace {
// zlib level 1, not 6: at level 6 a dataset's generation spent a quarter of its time in zlib.
// Level 1 stores the same pixels (lossless) in files about a sixth larger; one train
// intersection of the paper preset took 45 s instead of about 80 s (docs/dataset_format.md).
const std::vector<int> kPngParams = {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                                     cv::IMWRITE_PNG_STRATEGY_DEFAULT};

// libpng and OpenCV print their own lines to stderr for a damaged file ("libpng error: Read
// Error") before the caller's one-line error: decoding runs with stderr on /dev/null. One decode
// at a time, since the redirection is process-wide.
cv::Mat decode_quietly(const std::string& path, int flags) {
  static std::mutex one_at_a_time;
  const std::lock_guard<std::mutex> lock(one_at_a_time);
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO), null = ::open("/dev/null", O_WRONLY);
  if (saved >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
  cv::Mat m;
  try {
    m = cv::imread(path, flags);
  } catch (const cv::Exception&) {
    m = cv::Mat();
  }
  std::fflush(stderr);
  if (saved >= 0) ::dup2(saved, STDERR_FILENO);
  if (saved >= 0) ::close(saved);
  if (null >= 0) ::close(null);
  return m;
}
}  // namespace

void write_png(const std::string& path, const RgbImage& image) {
  TL_CHECK(image.width > 0 && image.height > 0 &&
               image.rgb.size() == static_cast<std::size_t>(image.width) * image.height * 3,
           "write_png: bad image " << image.width << "x" << image.height);
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr, kPngParams);
  } catch (const cv::Exception& e) {
    TL_CHECK(false, "cannot write " << path << ": " << e.what());
  }
  TL_CHECK(ok, "cannot write " << path);
}

RgbImage read_png(const std::string& path) {
  cv::Mat bgr = decode_quietly(path, cv::IMREAD_COLOR);
  TL_CHECK(!bgr.empty(), "cannot read image " << path);
  RgbImage out(bgr.cols, bgr.rows);
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, out.rgb.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return out;
}

void write_depth_png(const std::string& path, const DepthMap& depth) {
  TL_CHECK(depth.width > 0 && depth.height > 0 &&
               depth.depth.size() == static_cast<std::size_t>(depth.width) * depth.height,
           "write_depth_png: bad depth map " << depth.width << "x" << depth.height);
  cv::Mat mm(depth.height, depth.width, CV_16UC1);
  for (int v = 0; v < depth.height; ++v)
    for (int u = 0; u < depth.width; ++u) {
      const float d = depth.at(u, v);
      std::uint16_t q = 0;
      if (std::isfinite(d) && d > 0) q = static_cast<std::uint16_t>(std::min(65535.f, std::round(d / kDepthPngScale)));
      if (q == 0 && std::isfinite(d) && d > 0) q = 1;
      if (std::isinf(d) && d > 0) q = 0;
      mm.at<std::uint16_t>(v, u) = q;
    }
  bool ok = false;
  try {
    ok = cv::imwrite(path, mm, kPngParams);
  } catch (const cv::Exception& e) {
    TL_CHECK(false, "cannot write " << path << ": " << e.what());
  }
  TL_CHECK(ok, "cannot write " << path);
}

DepthMap read_depth_png(const std::string& path) {
  cv::Mat mm = decode_quietly(path, cv::IMREAD_UNCHANGED);
  TL_CHECK(!mm.empty(), "cannot read depth image " << path);
  TL_CHECK(mm.type() == CV_16UC1, "depth image " << path << " is not 16-bit grey");
  DepthMap out;
  out.width = mm.cols, out.height = mm.rows;
  out.depth.resize(static_cast<std::size_t>(mm.cols) * mm.rows);
  for (int v = 0; v < mm.rows; ++v)
    for (int u = 0; u < mm.cols; ++u)
      out.depth[static_cast<std::size_t>(v) * mm.cols + u] = mm.at<std::uint16_t>(v, u) * kDepthPngScale;
  return out;
}

}  // namespace trafficloc
