#include <opencv2/imgproc.hpp>

#include "trafficloc/core/error.hpp"
#include "trafficloc/io/image.hpp"

namespace trafficloc {

namespace {
void check_window(int width, int height, int x0, int y0, int w, int h, int out_w, int out_h) {
  TL_CHECK(w > 0 && h > 0 && out_w > 0 && out_h > 0 && x0 >= 0 && y0 >= 0 && x0 + w <= width && y0 + h <= height,
           "crop_resize: window " << w << "x" << h << "+" << x0 << "+" << y0 << " -> " << out_w << "x" << out_h
                                  << " does not fit the " << width << "x" << height << " image");
}
}  // namespace

RgbImage crop_resize(const RgbImage& image, int x0, int y0, int w, int h, int out_w, int out_h) {
  check_window(image.width, image.height, x0, y0, w, h, out_w, out_h);
  const cv::Mat src(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  RgbImage out(out_w, out_h);
  cv::Mat dst(out_h, out_w, CV_8UC3, out.rgb.data());
  const bool shrink = out_w < w;
  cv::resize(src(cv::Rect(x0, y0, w, h)), dst, dst.size(), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

DepthMap crop_resize(const DepthMap& depth, int x0, int y0, int w, int h, int out_w, int out_h) {
  check_window(depth.width, depth.height, x0, y0, w, h, out_w, out_h);
  DepthMap out{out_w, out_h, std::vector<float>(std::size_t(out_w) * out_h)};
  for (int v = 0; v < out_h; ++v) {
    const int sv = std::min(h - 1, int((v + 0.5) * h / out_h));
    for (int u = 0; u < out_w; ++u) {
      const int su = std::min(w - 1, int((u + 0.5) * w / out_w));
      out.depth[std::size_t(v) * out_w + u] = depth.at(x0 + su, y0 + sv);
    }
  }
  return out;
}

}  // namespace trafficloc
