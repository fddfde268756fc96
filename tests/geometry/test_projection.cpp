#include "trafficloc/geometry/projection.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>  // after Eigen
#include <random>

#include "trafficloc/core/error.hpp"

namespace trafficloc {
namespace {

Pose some_pose() {
  Pose T;
  T.R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
  T.t = {0.5, -1.0, 20.0};
  return T;
}

TEST(Projection, MatchesOpenCvProjectPoints) {
  const Intrinsics K{900, 880, 640.3, 355.7, 1280, 720};
  const Pose T = some_pose();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-8.f, 8.f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 500; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  const auto proj = project_points(pts, K, T);

  cv::Mat R_cv, K_cv, rvec;
  cv::eigen2cv(T.R, R_cv);
  cv::eigen2cv(K.K(), K_cv);
  cv::Rodrigues(R_cv, rvec);
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << T.t.x(), T.t.y(), T.t.z());
  std::vector<cv::Point3d> obj;
  for (const auto& p : pts) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, rvec, tvec, K_cv, cv::noArray(), img);
  int inside = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d x_cam = T * pts[i].cast<double>();
    EXPECT_NEAR(proj[i].depth, x_cam.z(), 1e-9);
    ASSERT_GT(proj[i].depth, 0);
    EXPECT_NEAR(proj[i].pixel.x(), img[i].x, 1e-6);
    EXPECT_NEAR(proj[i].pixel.y(), img[i].y, 1e-6);
    const bool expect_inside = img[i].x >= -0.5 && img[i].x < 1279.5 && img[i].y >= -0.5 &&
                               img[i].y < 719.5;
    EXPECT_EQ(proj[i].in_frustum, expect_inside);
    inside += expect_inside;
  }
  EXPECT_GT(inside, 50);
  EXPECT_LT(inside, 500);
}

TEST(Projection, BehindNearAndEdges) {
  const Intrinsics K{100, 100, 4.5, 2.5, 10, 6};
  const Pose I;
  EXPECT_FALSE(project_point({0, 0, -5}, K, I).in_frustum);
  EXPECT_FALSE(project_point({0, 0, 0.05}, K, I).in_frustum);  // nearer than 0.1 m
  EXPECT_TRUE(project_point({0, 0, 5}, K, I).in_frustum);
  // u = -0.5 is the left edge of the first pixel (inside), u = 9.5 the right edge (outside).
  EXPECT_TRUE(project_point({-5.0 * 0.05, 0, 5}, K, I).in_frustum);
  EXPECT_FALSE(project_point({5.0 * 0.05, 0, 5}, K, I).in_frustum);
  EXPECT_THROW(project_points({}, Intrinsics{}, I), Error);
}

TEST(Projection, DepthMapVisibility) {
  const Intrinsics K{10, 10, 1.5, 0.5, 4, 2};
  DepthMap dm{4, 2, {10, 10, 10, 10, 10, 0, 10, 10}};  // pixel (1,1) sees no surface
  const Pose I;
  // World points (camera = world here) that land exactly on given pixels.
  auto at_pixel = [&](double u, double v, double z) {
    return Eigen::Vector3f(float((u - K.cx) * z / K.fx), float((v - K.cy) * z / K.fy),
                           float(z));
  };
  const std::vector<Eigen::Vector3f> pts = {
      at_pixel(0, 0, 9),     // in front of the surface: visible
      at_pixel(0, 0, 12.5),  // behind by 2.5 m < 3 m margin: visible
      at_pixel(2, 0, 13.5),  // behind by 3.5 m: hidden
      at_pixel(1, 1, 100),   // no surface at that pixel: visible
      at_pixel(7, 0, 5),     // outside the image: not visible
  };
  const auto proj = project_points(pts, K, I);
  const auto vis = visible_in_depth_map(proj, K, dm, 3.0);
  EXPECT_EQ(vis, (std::vector<std::uint8_t>{1, 1, 0, 1, 0}));
  // Two-sided: 1 m in front of the surface is within the margin, the sky pixel is not a surface.
  EXPECT_EQ(visible_in_depth_map(proj, K, dm, 3.0, DepthTest::on_surface),
            (std::vector<std::uint8_t>{1, 1, 0, 0, 0}));
  EXPECT_EQ(visible_in_depth_map(proj, K, dm, 0.5, DepthTest::on_surface),
            (std::vector<std::uint8_t>{0, 0, 0, 0, 0}));
  EXPECT_THROW(visible_in_depth_map(proj, K, DepthMap{3, 2, std::vector<float>(6, 1.f)}),
               Error);
}

}  // namespace
}  // namespace trafficloc
