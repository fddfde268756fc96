#include "trafficloc/io/camera_effects.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

void apply_camera_effects(RgbImage& image, const CameraEffects& e, std::uint64_t seed) {
  TL_CHECK(e.blur_sigma >= 0 && e.noise_sigma >= 0 && std::isfinite(e.blur_sigma) && std::isfinite(e.noise_sigma),
           "camera effects: blur and noise must be finite and >= 0, got " << e.blur_sigma << " and " << e.noise_sigma);
  TL_CHECK(e.jpeg_quality >= 0 && e.jpeg_quality <= 100,
           "camera effects: JPEG quality must be 1-100 (0: none), got " << e.jpeg_quality);
  if (!e.any()) return;
  TL_CHECK(image.width > 0 && image.height > 0 && image.rgb.size() == std::size_t(image.width) * image.height * 3,
           "camera effects: the image is empty or its pixels do not match its size");
  cv::Mat m(image.height, image.width, CV_8UC3, image.rgb.data());  // wraps the pixels, no copy
  if (e.blur_sigma > 0) cv::GaussianBlur(m, m, cv::Size(0, 0), e.blur_sigma, e.blur_sigma, cv::BORDER_REFLECT_101);
  if (e.noise_sigma > 0) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> n(0.f, float(e.noise_sigma));
    for (std::uint8_t& v : image.rgb) v = std::uint8_t(std::clamp(std::lround(float(v) + n(rng)), 0l, 255l));
  }
  if (e.jpeg_quality > 0) {
    // OpenCV's codecs are BGR (the encoder's luma and chroma weights depend on the order).
    cv::Mat bgr;
    cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
    std::vector<std::uint8_t> bytes;
    TL_CHECK(cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, e.jpeg_quality}),
             "camera effects: JPEG encoding failed");
    const cv::Mat back = cv::imdecode(bytes, cv::IMREAD_COLOR);
    TL_CHECK(back.rows == image.height && back.cols == image.width && back.type() == CV_8UC3,
             "camera effects: JPEG decoding failed");
    cv::cvtColor(back, m, cv::COLOR_BGR2RGB);  // into the image's own pixels
  }
}

}  // namespace trafficloc
