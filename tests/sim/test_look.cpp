// The generator's looks: the default renders as before looks existed, the others change the
// lighting as described (same geometry), unknown names are refused, and only a look other than
// the default appears in a dataset's settings.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "trafficloc/core/error.hpp"
#include "trafficloc/sim/capture_protocol.hpp"
#include "trafficloc/sim/dataset_generator.hpp"
#include "trafficloc/sim/look.hpp"

using namespace trafficloc;
using namespace trafficloc::sim;

TEST(Look, TheDefaultIsTheLightingEveryDatasetHadBefore) {
  const Eigen::Vector3f sun = Eigen::Vector3f(0.1f, -0.5f, 0.7f).normalized();
  const Lighting l = lighting_for(look_named("clear"), sun), before;
  EXPECT_EQ(l.sun_direction, sun);
  EXPECT_EQ(l.sun_colour, before.sun_colour);
  EXPECT_EQ(l.sky_zenith, before.sky_zenith);
  EXPECT_EQ(l.sky_horizon, before.sky_horizon);
  EXPECT_EQ(l.exposure, before.exposure);
  EXPECT_FALSE(look_named("clear").camera.any());
  EXPECT_EQ(looks().front().name, "clear");
}

TEST(Look, DuskKeepsTheSunsAzimuthAtTenDegrees) {
  const Eigen::Vector3f sun = Eigen::Vector3f(0.6f, -0.3f, 0.7f).normalized();
  const Lighting l = lighting_for(look_named("dusk"), sun);
  EXPECT_NEAR(std::asin(l.sun_direction.z()) * 180 / M_PI, 10.0, 1e-4);
  EXPECT_NEAR(std::atan2(l.sun_direction.y(), l.sun_direction.x()), std::atan2(sun.y(), sun.x()), 1e-6);
  EXPECT_NEAR(l.sun_direction.norm(), 1.0, 1e-6);
  EXPECT_LT(l.sun_colour.z(), 0.5f * l.sun_colour.x()) << "an orange sun";
}

TEST(Look, OvercastFlattensTheShadowsAndCctvDegradesThePixels) {
  // From straight above a box with the scene's sun low in +x, the shadow lies on its -x side
  // (as Renderer.ShadowFallsAwayFromTheSun): dark under the clear sun, faint when overcast.
  TriangleMesh m;
  m.add_quad({-900, -900, 0}, {900, -900, 0}, {900, 900, 0}, {-900, 900, 0},
             {Material::grass, Eigen::Vector3f(0.2f, 0.3f, 0.1f), 0});
  m.add_box({20, 0}, 0, {4, 4, 3}, 0.3f, {Material::brick, Eigen::Vector3f(0.4f, 0.2f, 0.1f), 1});
  RayCaster world({&m});
  Pose T;
  T.R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.t = -T.R * Eigen::Vector3d(20, 0, 40);
  const Intrinsics K = Intrinsics::from_hfov(101, 101, M_PI / 3);
  const Eigen::Vector3f sun = Eigen::Vector3f(1, 0, 1).normalized();
  auto render = [&](const char* name) {
    const Look& look = look_named(name);
    RenderedView v = render_view(world, K, T, lighting_for(look, sun));
    apply_camera_effects(v.image, look.camera, 5);
    return v;
  };
  auto shadow_ratio = [&](const RenderedView& v) {
    auto brightness = [&](double x, double y) {
      const Eigen::Vector3d c = T * Eigen::Vector3d(x, y, 0);
      const std::uint8_t* p =
          v.image.at(int(std::lround(K.fx * c.x() / c.z() + K.cx)), int(std::lround(K.fy * c.y() / c.z() + K.cy)));
      return double(p[0]) + p[1] + p[2];
    };
    return brightness(16.0, 0) / brightness(24.5, 0);  // shadowed ground over lit ground
  };
  const RenderedView clear = render("clear"), overcast = render("overcast"), cctv = render("cctv");
  EXPECT_EQ(clear.depth.depth, overcast.depth.depth) << "a look changes no geometry";
  EXPECT_EQ(clear.depth.depth, cctv.depth.depth);
  EXPECT_LT(shadow_ratio(clear), 0.7);
  EXPECT_GT(shadow_ratio(overcast), 0.85);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < clear.image.rgb.size(); ++i) changed += clear.image.rgb[i] != cctv.image.rgb[i];
  EXPECT_GT(changed, clear.image.rgb.size() / 2) << "noise and JPEG touch most pixels";
}

TEST(Look, UnknownNamesAreRefusedAndOnlyOtherLooksAreRecorded) {
  EXPECT_THROW(look_named("foggy"), Error);
  GeneratorSettings s = preset_settings("small", 1);
  EXPECT_FALSE(nlohmann::json::parse(settings_json(s)).contains("look")) << "datasets made before looks resume";
  s.look = "dusk";
  EXPECT_EQ(nlohmann::json::parse(settings_json(s)).at("look"), "dusk");
  s.look = "foggy";
  EXPECT_THROW(generate_dataset(::testing::TempDir() + "/trafficloc_no_look", s), Error);
}
