#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "trafficloc/core/error.hpp"
#include "trafficloc/sim/intersection_scene.hpp"
#include "trafficloc/sim/world_style.hpp"

using namespace trafficloc;
using namespace trafficloc::sim;

namespace {
bool same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.vertices.size() != b.vertices.size() || a.triangles.size() != b.triangles.size()) return false;
  for (std::size_t i = 0; i < a.vertices.size(); ++i)
    if (std::memcmp(a.vertices[i].data(), b.vertices[i].data(), sizeof(float) * 3) != 0) return false;
  for (std::size_t i = 0; i < a.triangles.size(); ++i)
    if (a.triangles[i] != b.triangles[i] || a.surfaces[i].material != b.surfaces[i].material ||
        a.surfaces[i].object != b.surfaces[i].object)
      return false;
  return true;
}
}  // namespace

TEST(Scene, EightStylesSevenSeenOneUnseen) {
  const auto& s = world_styles();
  ASSERT_EQ(s.size(), 8u);
  int seen = 0;
  std::set<std::string> names;
  for (const auto& w : s) seen += w.seen, names.insert(w.name);
  EXPECT_EQ(seen, 7);
  EXPECT_FALSE(s.back().seen);
  EXPECT_EQ(names.size(), 8u);
  EXPECT_THROW(world_style("moon_base"), Error);
}

TEST(Scene, SameSeedSameSceneOtherSeedOtherScene) {
  const auto& style = world_style("city");
  const auto a = build_intersection_scene(style, 11), b = build_intersection_scene(style, 11);
  const auto c = build_intersection_scene(style, 12);
  EXPECT_TRUE(same_mesh(a.static_world, b.static_world));
  EXPECT_TRUE(same_mesh(a.map_only, b.map_only));
  EXPECT_TRUE(same_mesh(a.dynamic_objects(5), b.dynamic_objects(5)));
  EXPECT_FALSE(same_mesh(a.static_world, c.static_world));
  EXPECT_FALSE(same_mesh(a.dynamic_objects(5), a.dynamic_objects(6)));  // traffic moves
}

TEST(Scene, EveryStyleBuildsAValidWorld) {
  for (const auto& style : world_styles())
    for (std::uint64_t seed : {1ull, 2ull, 3ull}) {
      const auto scene = build_intersection_scene(style, seed);
      const auto& m = scene.static_world;
      ASSERT_EQ(m.surfaces.size(), m.triangles.size());
      EXPECT_GT(m.triangle_count(), 3000u) << style.name;
      for (const auto& v : m.vertices) ASSERT_TRUE(v.allFinite());
      for (const auto& t : m.triangles)
        for (int k = 0; k < 3; ++k) ASSERT_LT(t[k], m.vertices.size());
      EXPECT_GE(scene.arms.size(), 3u);
      EXPECT_LE(scene.arms.size(), 4u);
      // Buildings (tall boxes) exist in every style; materials are varied.
      std::set<Material> materials;
      for (const auto& s : m.surfaces) materials.insert(s.material);
      EXPECT_GE(materials.size(), 12u) << style.name;
      int tall = 0;
      for (const auto& b : scene.static_boxes) tall += b.size.z() > 3.f && b.size.x() > 5.f;
      EXPECT_GT(tall, 0) << style.name << " seed " << seed;
      EXPECT_GT(scene.sun_direction.z(), 0.4f);
    }
}

TEST(Scene, MovingObjectsStayClearOfStaticOnes) {
  const auto scene = build_intersection_scene(world_style("downtown"), 4);
  std::vector<ObjectBox> boxes;
  const auto mesh = scene.dynamic_objects(1, &boxes);
  EXPECT_GT(boxes.size(), 5u);
  for (const auto& b : boxes)
    for (const auto& s : scene.static_boxes) {
      // Centre of a moving object never inside a static footprint.
      EXPECT_FALSE(s.contains(Eigen::Vector3f(b.centre.x(), b.centre.y(), s.base_z + 0.1f)));
    }
  // Every moving triangle belongs to a listed moving object.
  std::set<std::uint32_t> ids;
  for (const auto& b : boxes) ids.insert(b.object);
  for (const auto& s : mesh.surfaces) EXPECT_TRUE(ids.count(s.object));
}
