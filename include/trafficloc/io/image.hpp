#pragma once
// 8-bit sRGB RGB images in memory (row-major, interleaved R, G, B) and their PNG files; depth
// maps as 16-bit PNG in millimetres.
#include <cstdint>
#include <string>
#include <vector>

#include "trafficloc/geometry/projection.hpp"

namespace trafficloc {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}
  std::uint8_t* at(int u, int v) { return &rgb[(static_cast<std::size_t>(v) * width + u) * 3]; }
  const std::uint8_t* at(int u, int v) const { return &rgb[(static_cast<std::size_t>(v) * width + u) * 3]; }
};

// PNG with fixed compression settings, so the same image gives the same bytes. Throws
// trafficloc::Error on failure.
void write_png(const std::string& path, const RgbImage& image);
RgbImage read_png(const std::string& path);

// Depth PNG: 16-bit grey, millimetres of camera-frame z; 0 = no surface; values beyond
// 65.534 m saturate at 65535. Reading gives metres, 0 where there was no surface.
constexpr float kDepthPngScale = 0.001f;  // metres per unit
void write_depth_png(const std::string& path, const DepthMap& depth);
DepthMap read_depth_png(const std::string& path);

}  // namespace trafficloc

namespace trafficloc {
// The window [x0, x0 + w) x [y0, y0 + h) of an image resized to out_w x out_h (area averaging
// when shrinking, bilinear when growing; pixel centres as in resize_intrinsics). Throws
// trafficloc::Error when the window leaves the image.
RgbImage crop_resize(const RgbImage& image, int x0, int y0, int w, int h, int out_w, int out_h);
// The same window of a depth map, nearest neighbour (depths must not be blended across edges).
DepthMap crop_resize(const DepthMap& depth, int x0, int y0, int w, int h, int out_w, int out_h);
}  // namespace trafficloc
