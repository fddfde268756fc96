// Street furniture: street trees, lamps, traffic lights or stop signs, signs, bus stops, bushes,
// trees in the lots and fences along fields.
#include <cmath>

#include "scene_parts.hpp"

namespace trafficloc::sim::detail {

using Eigen::Vector2f;
using Eigen::Vector3f;

namespace {

Vector3f at(const Vector2f& p, float z) { return {p.x(), p.y(), z}; }

bool place(BuildContext& ctx, const Vector2f& p, float radius, float height, std::uint32_t id) {
  ObjectBox b{p, {2 * radius, 2 * radius, height}, 0, 0, id};
  if (!ctx.footprints.free(b, 0.2f)) return false;
  ctx.footprints.add(b);
  return true;
}

void add_lamp(BuildContext& ctx, const Vector2f& p, const Vector2f& to_road, float z) {
  const std::uint32_t id = ctx.new_object();
  if (!place(ctx, p, 0.3f, 8, id)) return;
  const Surface metal = surface(Material::metal, {0.25f, 0.26f, 0.27f}, id);
  const float h = float(ctx.rng.uniform(7, 9));
  ctx.mesh.add_prism(p, z, z + h, 0.09f, 6, metal);
  const float arm = 1.8f;
  ctx.mesh.add_box(p + 0.5f * arm * to_road, z + h - 0.1f, {arm, 0.1f, 0.1f}, yaw_of(to_road), metal);
  ctx.mesh.add_box(p + arm * to_road, z + h - 0.25f, {0.6f, 0.3f, 0.18f}, yaw_of(to_road),
                   surface(Material::lamp, {0.8f, 0.78f, 0.7f}, id));
}

// A traffic light on the right of inbound traffic with a mast arm over its lanes.
void add_traffic_light(BuildContext& ctx, const RoadArm& arm, float s, float z) {
  const std::uint32_t id = ctx.new_object();
  const Vector2f base = s * arm.direction + (arm.half_width + 0.6f) * arm.normal;
  if (!place(ctx, base, 0.3f, 6, id)) return;
  const Surface metal = surface(Material::metal, {0.2f, 0.2f, 0.18f}, id);
  const Surface housing = surface(Material::metal, {0.05f, 0.05f, 0.05f}, id);
  const float h = 5.8f;
  ctx.mesh.add_prism(base, z, z + h + 0.3f, 0.13f, 8, metal);
  const float reach = arm.half_width - 0.5f * arm.median - 1.0f;
  const Vector2f in = -arm.normal;
  ctx.mesh.add_box(base + 0.5f * reach * in, z + h, {reach, 0.12f, 0.15f}, yaw_of(in), metal);
  ctx.overhead.push_back({base + 0.5f * reach * in, {reach + 0.4f, 0.8f, 1.6f}, yaw_of(in), z + h - 1.25f, id});
  const int heads = std::max(1, arm.lanes_in);
  for (int k = 0; k < heads; ++k) {
    const float lateral = 0.5f * arm.median + (k + 0.5f) * arm.lane_width;
    const Vector2f c = s * arm.direction + lateral * arm.normal;
    ctx.mesh.add_box(c, z + h - 1.1f, {0.3f, 0.4f, 1.1f}, yaw_of(arm.direction), housing);
    // Lenses on the face looking at the inbound traffic (out along the arm).
    const int lit = ctx.rng.integer(0, 2);
    const Vector3f colours[3] = {{0.9f, 0.05f, 0.02f}, {0.9f, 0.6f, 0.02f}, {0.05f, 0.9f, 0.2f}};
    for (int l = 0; l < 3; ++l) {
      const Vector2f f = c + 0.16f * arm.direction;
      const float zc = z + h - 0.25f - 0.32f * l;
      const Vector3f tint = l == lit ? colours[l] : Vector3f(colours[l] * 0.15f);
      ctx.mesh.add_quad(at(f - 0.11f * arm.normal, zc - 0.11f), at(f + 0.11f * arm.normal, zc - 0.11f),
                        at(f + 0.11f * arm.normal, zc + 0.11f), at(f - 0.11f * arm.normal, zc + 0.11f),
                        surface(Material::lamp, tint, id));
    }
  }
  // A pedestrian signal on the pole.
  ctx.mesh.add_box(base + 0.2f * arm.normal, z + 2.4f, {0.25f, 0.25f, 0.5f}, yaw_of(arm.direction), housing);
}

void add_sign(BuildContext& ctx, const Vector2f& p, const Vector2f& facing, float z, bool stop) {
  const std::uint32_t id = ctx.new_object();
  if (!place(ctx, p, 0.2f, 3, id)) return;
  const Surface metal = surface(Material::metal, {0.5f, 0.5f, 0.5f}, id);
  const float h = stop ? 2.2f : float(ctx.rng.uniform(2.0, 2.8));
  ctx.mesh.add_prism(p, z, z + h + 0.4f, 0.04f, 6, metal);
  const Vector2f side(-facing.y(), facing.x());
  const Vector2f f = p + 0.06f * facing;
  const float zc = z + h + 0.35f;
  Vector3f tint;
  if (stop) {
    tint = {0.6f, 0.03f, 0.03f};
  } else {
    const Vector3f options[4] = {{0.05f, 0.15f, 0.55f}, {0.7f, 0.7f, 0.7f}, {0.7f, 0.55f, 0.05f}, {0.05f, 0.35f, 0.1f}};
    tint = options[ctx.rng.integer(0, 3)];
  }
  const Surface face = surface(Material::sign_face, tint, id);
  if (stop) {
    std::vector<Vector3f> pts;
    for (int k = 0; k < 8; ++k) {
      const float a = float(M_PI / 8 + k * M_PI / 4);
      pts.push_back(at(f + 0.38f * std::cos(a) * side, zc + 0.38f * std::sin(a)));
    }
    for (int k = 1; k + 1 < 8; ++k) ctx.mesh.add_triangle(pts[0], pts[k], pts[k + 1], face);
  } else {
    const float w = float(ctx.rng.uniform(0.3, 0.5)), hh = float(ctx.rng.uniform(0.3, 0.6));
    ctx.mesh.add_quad(at(f - w * side, zc - hh), at(f + w * side, zc - hh), at(f + w * side, zc + hh),
                      at(f - w * side, zc + hh), face);
  }
  ctx.mesh.add_box(p, zc - 0.4f, {0.02f, 0.8f, 0.8f}, yaw_of(facing), metal);
}

void add_bus_stop(BuildContext& ctx, const Vector2f& c, const Vector2f& along, const Vector2f& back, float z) {
  const std::uint32_t id = ctx.new_object();
  ObjectBox b{c, {4.2f, 1.8f, 2.6f}, yaw_of(along), 0, id};
  if (!ctx.footprints.free(b, 0.2f)) return;
  ctx.footprints.add(b);
  const Surface metal = surface(Material::metal, {0.3f, 0.32f, 0.34f}, id);
  const Surface glass = surface(Material::glass, {0.1f, 0.12f, 0.12f}, id);
  ctx.mesh.add_box(c, z + 2.5f, {4.2f, 1.8f, 0.1f}, yaw_of(along), metal);
  ctx.mesh.add_box(c + 0.8f * back, z + 0.1f, {4.0f, 0.05f, 2.3f}, yaw_of(along), glass);
  for (float s : {-2.f, 2.f})
    for (float t : {-0.8f, 0.8f}) ctx.mesh.add_box(c + s * along + t * back, z, {0.08f, 0.08f, 2.5f}, 0, metal);
  ctx.mesh.add_box(c + 0.5f * back, z, {2.5f, 0.4f, 0.45f}, yaw_of(along), metal);  // bench
  ctx.mesh.add_box(c + 2.1f * along, z, {0.1f, 1.2f, 2.2f}, yaw_of(along),
                   surface(Material::sign_face, {0.6f, 0.55f, 0.4f}, id));
}

}  // namespace

void build_street_furniture(BuildContext& ctx, const IntersectionScene& scene,
                            const std::vector<Sector>& sectors) {
  const WorldStyle& st = ctx.style;
  const float z = st.curb_height;
  const bool walk = st.sidewalk_width > 0;
  // Traffic control at every arm.
  for (const auto& arm : scene.arms) {
    const float s = arm.entry + (st.crosswalks ? 4.4f : 1.2f);
    if (st.traffic_lights) {
      add_traffic_light(ctx, arm, s, z);
    } else {
      add_sign(ctx, s * arm.direction + (arm.half_width + 0.5f) * arm.normal, arm.direction, z, true);
    }
  }
  for (const auto& sec : sectors) {
    for (int li = 0; li < 2; ++li) {
      const Vector2f u = li == 0 ? sec.ua : sec.ub, n = li == 0 ? sec.na : sec.mb;
      const Vector2f t = li == 0 ? sec.ta : sec.tb;
      const Vector2f foot = t - t.dot(u) * u;
      const float s0 = t.dot(u);
      // Lamps near the curb, light arm over the road.
      if (st.lamp_spacing > 0) {
        for (float s = s0 + 2.f + float(ctx.rng.uniform(0, st.lamp_spacing)); s < kFar - 10; s += st.lamp_spacing)
          add_lamp(ctx, foot + s * u + (walk ? 0.45f : 1.2f) * n, -n, z);
      }
      // Street trees: in the sidewalk, or in a row along the field edge.
      if (st.tree_spacing > 0) {
        const float lateral = walk ? (st.sidewalk_width > 2.5f ? 1.2f : st.sidewalk_width + 1.0f)
                                   : float(ctx.rng.uniform(2.5, 5));
        for (float s = s0 + 4.f + float(ctx.rng.uniform(0, st.tree_spacing)); s < kFar - 5; s += st.tree_spacing * float(ctx.rng.uniform(0.7, 1.3))) {
          const Vector2f p = foot + s * u + lateral * n;
          if (!walk && ctx.rng.chance(0.35)) continue;
          const std::uint32_t id = ctx.new_object();
          const float h = float(ctx.rng.uniform(5, 10));
          if (place(ctx, p, 0.45f * h, h, id)) add_tree(ctx.mesh, p, z, h, ctx.rng, id);
        }
      }
      // A sign or two facing the traffic.
      for (int k = 0; k < 2; ++k) {
        const float s = s0 + float(ctx.rng.uniform(8, 50));
        add_sign(ctx, foot + s * u + (walk ? 0.35f : 0.8f) * n, ctx.rng.chance(0.5) ? u : Vector2f(-u), z, false);
      }
      if (walk && st.sidewalk_width >= 2.5f && ctx.rng.chance(st.bus_stop_prob)) {
        const float s = s0 + float(ctx.rng.uniform(12, 40));
        add_bus_stop(ctx, foot + s * u + (st.sidewalk_width - 1.1f) * n, u, n, z);
      }
      // Field fences along the road (countryside).
      if (!walk && ctx.rng.chance(st.fence_prob)) {
        const std::uint32_t id = ctx.new_object();
        const Surface wood = surface(Material::bark, {0.3f, 0.22f, 0.14f}, id);
        const float lateral = 1.6f;
        for (float s = s0 + 3.f; s < kFar - 5; s += 3.f) {
          const Vector2f p = foot + s * u + lateral * n;
          if (!sec.in_lot(p, 0.1f)) continue;
          ctx.mesh.add_box(p, z, {0.12f, 0.12f, 1.2f}, yaw_of(u), wood);
          ctx.mesh.add_box(p + 1.5f * u, z + 0.55f, {3.f, 0.06f, 0.12f}, yaw_of(u), wood);
          ctx.mesh.add_box(p + 1.5f * u, z + 0.95f, {3.f, 0.06f, 0.12f}, yaw_of(u), wood);
        }
      }
    }
    // Trees and bushes scattered in the open parts of the lot, near enough to be seen.
    auto scatter = [&](float density, bool tree) {
      if (density <= 0) return;
      const int count = int(density * 256.f);  // attempts over 160 m x 160 m
      for (int k = 0; k < count; ++k) {
        const Vector2f p(float(ctx.rng.uniform(-80, 80)), float(ctx.rng.uniform(-80, 80)));
        if (!sec.in_lot(p, 1.5f)) continue;
        const std::uint32_t id = ctx.new_object();
        const float h = tree ? float(ctx.rng.uniform(5, 12)) : 1.f;
        if (!place(ctx, p, tree ? 0.45f * h : 0.6f, h, id)) continue;
        if (tree) add_tree(ctx.mesh, p, z, h, ctx.rng, id);
        else add_bush(ctx.mesh, p, z, float(ctx.rng.uniform(0.8, 1.8)), ctx.rng, id);
      }
    };
    scatter(st.lot_tree_density, true);
    scatter(st.bush_density, false);
  }
}

}  // namespace trafficloc::sim::detail
