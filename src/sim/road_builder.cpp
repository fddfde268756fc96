// Road surfaces, lane markings, stop lines, crosswalks, curbs, sidewalks, lots, medians and the
// plaza island.
#include <cmath>

#include "scene_parts.hpp"

namespace trafficloc::sim::detail {

using Eigen::Vector2f;
using Eigen::Vector3f;

namespace {

constexpr float kPaintZ = 0.012f;  // markings float just above the asphalt

Vector3f at(const Vector2f& p, float z) { return {p.x(), p.y(), z}; }

// A flat rectangle on arm coordinates (s along the arm, l across it).
void arm_rect(TriangleMesh& mesh, const RoadArm& arm, float s0, float s1, float l0, float l1,
              float z, const Surface& surf) {
  auto p = [&](float s, float l) { return at(s * arm.direction + l * arm.normal, z); };
  mesh.add_quad(p(s0, l0), p(s1, l0), p(s1, l1), p(s0, l1), surf);
}

void dashed_line(TriangleMesh& mesh, const RoadArm& arm, float s0, float s1, float l, float width,
                 float dash, float gap, const Surface& surf) {
  for (float s = s0; s < s1; s += dash + gap)
    arm_rect(mesh, arm, s, std::min(s + dash, s1), l - 0.5f * width, l + 0.5f * width, kPaintZ, surf);
}

// Vertical band between two 2D points from z0 to z1.
void wall(TriangleMesh& mesh, const Vector2f& a, const Vector2f& b, float z0, float z1,
          const Surface& s) {
  mesh.add_quad(at(a, z0), at(b, z0), at(b, z1), at(a, z1), s);
}

void build_markings(BuildContext& ctx, const IntersectionScene& scene, const RoadArm& arm) {
  const WorldStyle& st = ctx.style;
  const Surface white = surface(Material::paint_white, {0.75f, 0.75f, 0.72f}, 0);
  const Surface yellow = surface(Material::paint_yellow, {0.7f, 0.5f, 0.08f}, 0);
  const float start = arm.entry + (st.crosswalks ? 5.0f : 1.5f);
  const float end = kRoadFar * 0.5f;
  const float inner = 0.5f * arm.median;
  const float lanes_edge_in = inner + arm.lanes_in * arm.lane_width;
  const float lanes_edge_out = inner + arm.lanes_out * arm.lane_width;
  // Centre line(s)
  if (arm.median <= 0) {
    if (st.yellow_centre_line) {
      arm_rect(ctx.mesh, arm, start - 0.6f, end, 0.08f, 0.2f, kPaintZ, yellow);
      arm_rect(ctx.mesh, arm, start - 0.6f, end, -0.2f, -0.08f, kPaintZ, yellow);
    } else if (st.lane_markings || arm.lanes_in > 1) {
      dashed_line(ctx.mesh, arm, start, end, 0.f, 0.15f, 3.f, 5.f, white);
    } else {
      dashed_line(ctx.mesh, arm, start, end, 0.f, 0.12f, 2.f, 8.f, white);
    }
  }
  if (!st.lane_markings) return;
  // Lane dividers
  for (int k = 1; k < arm.lanes_in; ++k)
    dashed_line(ctx.mesh, arm, start, end, inner + k * arm.lane_width, 0.15f, 3.f, 6.f, white);
  for (int k = 1; k < arm.lanes_out; ++k)
    dashed_line(ctx.mesh, arm, start, end, -(inner + k * arm.lane_width), 0.15f, 3.f, 6.f, white);
  // Edge lines between the lanes and the parking strip / shoulder
  arm_rect(ctx.mesh, arm, start, end, lanes_edge_in + 0.05f, lanes_edge_in + 0.2f, kPaintZ, white);
  arm_rect(ctx.mesh, arm, start, end, -lanes_edge_out - 0.2f, -lanes_edge_out - 0.05f, kPaintZ, white);
  // Stop line over the inbound lanes, crosswalk across the whole road
  if (st.crosswalks) {
    const float stop = arm.entry + 4.4f;
    arm_rect(ctx.mesh, arm, stop, stop + 0.45f, inner + 0.1f, lanes_edge_in, kPaintZ, white);
    const float c0 = arm.entry + 0.8f, c1 = arm.entry + 3.8f;
    for (float l = -arm.half_width + 0.4f; l + 0.5f < arm.half_width - 0.3f; l += 1.0f)
      arm_rect(ctx.mesh, arm, c0, c1, l, l + 0.5f, kPaintZ, white);
  } else {
    const float stop = arm.entry + 1.0f;
    arm_rect(ctx.mesh, arm, stop, stop + 0.35f, inner + 0.1f, lanes_edge_in, kPaintZ, white);
  }
  (void)scene;
}

void build_median(BuildContext& ctx, const RoadArm& arm) {
  if (arm.median <= 0) return;
  const float h = ctx.style.curb_height > 0.1f ? ctx.style.curb_height : 0.15f;
  const float s0 = arm.entry + 5.f, s1 = kFar;
  const float half = 0.5f * arm.median;
  const std::uint32_t id = ctx.new_object();
  const Surface curb = surface(Material::curb, {0.5f, 0.5f, 0.48f}, id);
  const Surface grass = surface(Material::grass, ctx.style.lot, id);
  auto p = [&](float s, float l) { return Vector2f(s * arm.direction + l * arm.normal); };
  arm_rect(ctx.mesh, arm, s0, s1, -half + 0.2f, half - 0.2f, h, grass);
  arm_rect(ctx.mesh, arm, s0, s1, half - 0.2f, half, h, curb);
  arm_rect(ctx.mesh, arm, s0, s1, -half, -half + 0.2f, h, curb);
  wall(ctx.mesh, p(s0, -half), p(s1, -half), 0, h, curb);
  wall(ctx.mesh, p(s0, half), p(s1, half), 0, h, curb);
  wall(ctx.mesh, p(s0, -half), p(s0, half), 0, h, curb);
  for (float s = s0 + 6.f; s < 70.f; s += 12.f) {
    const float th = float(ctx.rng.uniform(6, 9));
    add_tree(ctx.mesh, p(s, 0), h, th, ctx.rng, ctx.new_object());
    ObjectBox b{p(s, 0), {0.9f * th, 0.9f * th, th}, 0, 0, 0};
    ctx.footprints.add(b);
  }
}

void build_sector(BuildContext& ctx, const Sector& s) {
  const WorldStyle& st = ctx.style;
  const bool has_sidewalk = st.sidewalk_width > 0;
  const float width = has_sidewalk ? st.sidewalk_width : 1.0f;
  const float z = st.curb_height;
  const std::uint32_t id = ctx.new_object();
  const Surface walk = has_sidewalk ? surface(Material::sidewalk, st.sidewalk, id)
                                    : surface(Material::dirt, {0.25f, 0.2f, 0.14f}, id);
  const Surface curb = surface(Material::curb, {0.5f, 0.5f, 0.48f}, id);
  const Material lot_material = st.lot_is_field ? Material::field
                                : st.lot_is_paved ? Material::stone : Material::grass;
  const Surface lot = surface(lot_material, st.lot_is_paved ? Vector3f(st.sidewalk * 0.9f) : st.lot, id);

  // Straight strips of sidewalk along both lines, and the rounded corner between them.
  const Vector2f ta_far = s.ta + kFar * s.ua, tb_far = s.tb + kFar * s.ub;
  ctx.mesh.add_quad(at(s.ta, z), at(ta_far, z), at(ta_far + width * s.na, z), at(s.ta + width * s.na, z), walk);
  ctx.mesh.add_quad(at(s.tb, z), at(tb_far, z), at(tb_far + width * s.mb, z), at(s.tb + width * s.mb, z), walk);
  constexpr int kArc = 8;
  for (int k = 0; k < kArc; ++k) {
    const float t0 = float(k) / kArc, t1 = float(k + 1) / kArc;
    ctx.mesh.add_quad(at(s.arc_point(t0, s.radius), z), at(s.arc_point(t1, s.radius), z),
                      at(s.arc_point(t1, s.radius - width), z), at(s.arc_point(t0, s.radius - width), z),
                      walk);
    wall(ctx.mesh, s.arc_point(t0, s.radius), s.arc_point(t1, s.radius), 0, z, curb);
  }
  wall(ctx.mesh, s.ta, ta_far, 0, z, curb);
  wall(ctx.mesh, s.tb, tb_far, 0, z, curb);
  ctx.mesh.add_convex_polygon(s.lot, z, lot);
}

void build_island(BuildContext& ctx, const IntersectionScene& scene) {
  if (!scene.plaza) return;
  const float r = scene.island_radius;
  const std::uint32_t id = ctx.new_object();
  const Surface curb = surface(Material::curb, {0.55f, 0.55f, 0.52f}, id);
  const Surface top = surface(ctx.style.lot_is_paved ? Material::stone : Material::grass,
                              ctx.style.lot_is_paved ? Vector3f(0.4f, 0.38f, 0.35f) : ctx.style.lot, id);
  std::vector<Vector2f> ring;
  constexpr int kSides = 28;
  for (int k = 0; k < kSides; ++k) {
    const float a = 6.2831853f * k / kSides;
    ring.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  const float h = 0.2f;
  for (int k = 0; k < kSides; ++k) wall(ctx.mesh, ring[k], ring[(k + 1) % kSides], 0, h, curb);
  ctx.mesh.add_convex_polygon(ring, h, top);
  // A low monument and flower beds: nothing tall at the centre, where cameras are placed.
  const std::uint32_t mid = ctx.new_object();
  const Surface stone = surface(Material::stone, {0.5f, 0.48f, 0.44f}, mid);
  ctx.mesh.add_box({0, 0}, h, {2.4f, 2.4f, 1.0f}, 0.3f, stone);
  ctx.mesh.add_prism({0, 0}, h + 1.0f, h + 3.0f, 0.35f, 8, stone);
  for (int k = 0; k < 6; ++k) {
    const float a = 6.2831853f * (k + 0.5f) / 6;
    add_bush(ctx.mesh, 0.6f * r * Vector2f(std::cos(a), std::sin(a)), h, 1.2f, ctx.rng, ctx.new_object());
  }
  ctx.footprints.add({{0, 0}, {2 * r, 2 * r, 5}, 0, 0, id});
}

}  // namespace

void build_roads(BuildContext& ctx, const IntersectionScene& scene, const std::vector<Sector>& sectors) {
  const WorldStyle& st = ctx.style;
  // Ground far away, below the road: the lot material of the style.
  const Surface far_ground = surface(st.lot_is_field ? Material::field : Material::grass,
                                     st.lot_is_paved ? Vector3f(0.18f, 0.25f, 0.1f) : st.lot, 0);
  const float g = 1500.f;
  ctx.mesh.add_quad({-g, -g, -0.05f}, {g, -g, -0.05f}, {g, g, -0.05f}, {-g, g, -0.05f}, far_ground);
  // Asphalt: the junction disc and a strip per arm.
  const Surface asphalt = surface(Material::asphalt, st.asphalt, 0);
  float reach = 0;
  for (const auto& a : scene.arms) reach = std::max(reach, a.entry + a.half_width);
  std::vector<Vector2f> disc;
  for (int k = 0; k < 24; ++k) {
    const float ang = 6.2831853f * k / 24;
    disc.emplace_back(reach * std::cos(ang), reach * std::sin(ang));
  }
  ctx.mesh.add_convex_polygon(disc, 0.f, asphalt);
  for (const auto& arm : scene.arms) {
    arm_rect(ctx.mesh, arm, 0.f, kRoadFar, -arm.half_width, arm.half_width, 0.f, asphalt);
    build_markings(ctx, scene, arm);
    build_median(ctx, arm);
  }
  for (const auto& s : sectors) build_sector(ctx, s);
  build_island(ctx, scene);
}

}  // namespace trafficloc::sim::detail
