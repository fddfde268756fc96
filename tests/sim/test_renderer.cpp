#include <gtest/gtest.h>

#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/sim/capture_protocol.hpp"
#include "trafficloc/sim/renderer.hpp"

using namespace trafficloc;
using namespace trafficloc::sim;

namespace {
TriangleMesh ground_with_box() {
  TriangleMesh m;
  m.add_quad({-900, -900, 0}, {900, -900, 0}, {900, 900, 0}, {-900, 900, 0},
             {Material::grass, Eigen::Vector3f(0.2f, 0.3f, 0.1f), 0});
  m.add_box({20, 0}, 0, {4, 4, 3}, 0.3f, {Material::brick, Eigen::Vector3f(0.4f, 0.2f, 0.1f), 1});
  return m;
}
}  // namespace

TEST(Renderer, DepthOfTheGroundMatchesTheAnalyticIntersection) {
  TriangleMesh m;
  m.add_quad({-900, -900, 0}, {900, -900, 0}, {900, 900, 0}, {-900, 900, 0},
             {Material::asphalt, Eigen::Vector3f::Constant(0.1f), 0});
  RayCaster world({&m});
  const Intrinsics K = Intrinsics::from_hfov(96, 54, M_PI / 2);
  const Pose T = camera_pose({3, -2, 7}, 0.7, 20 * M_PI / 180);
  const RenderedView v = render_view(world, K, T, Lighting{});
  ASSERT_EQ(v.depth.width, 96);
  int ground = 0, sky = 0;
  for (int y = 0; y < K.height; ++y)
    for (int x = 0; x < K.width; ++x) {
      const Eigen::Vector3d d_cam((x - K.cx) / K.fx, (y - K.cy) / K.fy, 1.0);
      const Eigen::Vector3d d_world = T.R.transpose() * d_cam;  // z_cam = 1 along this ray
      const double depth = v.depth.at(x, y);
      if (d_world.z() < -1e-3 && 7.0 / -d_world.z() < 1500) {
        EXPECT_NEAR(depth, 7.0 / -d_world.z(), 1e-3 * (7.0 / -d_world.z())) << x << "," << y;
        ++ground;
      } else if (d_world.z() > 1e-3) {
        EXPECT_EQ(depth, 0.f);
        ++sky;
      }
    }
  EXPECT_GT(ground, 1000);
  EXPECT_GT(sky, 100);
}

TEST(Renderer, SameImageWhateverTheThreadsAndAntiAliasingOnlyTouchesEdges) {
  const TriangleMesh m = ground_with_box();
  RayCaster world({&m});
  const Intrinsics K = Intrinsics::from_hfov(128, 72, M_PI / 2);
  const Pose T = camera_pose({0, 0, 6}, 0, 15 * M_PI / 180);
  RenderOptions one, two, flat;
  one.threads = 1, two.threads = 2, flat.antialias = false;
  const auto a = render_view(world, K, T, Lighting{}, one);
  const auto b = render_view(world, K, T, Lighting{}, two);
  const auto c = render_view(world, K, T, Lighting{}, flat);
  EXPECT_EQ(a.image.rgb, b.image.rgb);
  EXPECT_EQ(a.depth.depth, b.depth.depth);
  EXPECT_EQ(a.depth.depth, c.depth.depth);  // depth comes from the centre rays
  std::size_t changed = 0;
  for (std::size_t i = 0; i < a.image.rgb.size(); ++i) changed += a.image.rgb[i] != c.image.rgb[i];
  EXPECT_GT(changed, 0u);                       // the box outline and the horizon are smoothed
  EXPECT_LT(changed, a.image.rgb.size() / 4);   // but most pixels are single-sample
  EXPECT_GT(a.rays, std::size_t(K.width * K.height));  // primary + shadow rays
}

TEST(Renderer, ShadowFallsAwayFromTheSun) {
  const TriangleMesh m = ground_with_box();
  RayCaster world({&m});
  // Camera straight above the box, sun low in +x: the shadow lies on the -x side of the box.
  Pose T;
  T.R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.t = -T.R * Eigen::Vector3d(20, 0, 40);
  Lighting light;
  light.sun_direction = Eigen::Vector3f(1, 0, 1).normalized();
  const Intrinsics K = Intrinsics::from_hfov(101, 101, M_PI / 3);
  const auto v = render_view(world, K, T, light);
  auto brightness = [&](double x, double y) {
    // pixel of world point (x, y, 0)
    const Eigen::Vector3d c = T * Eigen::Vector3d(x, y, 0);
    const int u = int(std::lround(K.fx * c.x() / c.z() + K.cx)), w = int(std::lround(K.fy * c.y() / c.z() + K.cy));
    const auto* p = v.image.at(u, w);
    return int(p[0]) + p[1] + p[2];
  };
  EXPECT_LT(brightness(16.0, 0), brightness(24.5, 0) * 0.7);  // shadowed ground vs lit ground
}

TEST(Renderer, InvalidIntrinsicsThrow) {
  const TriangleMesh m = ground_with_box();
  RayCaster world({&m});
  EXPECT_THROW(render_view(world, Intrinsics{}, Pose{}, Lighting{}), Error);
}
