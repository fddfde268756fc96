// Buildings along the block frontages: towers, mid-rise blocks, terraced shops, houses with
// gable roofs and farm buildings, with windows, doors, parapets and roofs.
#include <cmath>

#include "scene_parts.hpp"

namespace trafficloc::sim::detail {

using Eigen::Vector2f;
using Eigen::Vector3f;

namespace {

Vector3f at(const Vector2f& p, float z) { return {p.x(), p.y(), z}; }

struct Footprint {
  Vector2f centre, ax, ay;  // ay points from the street into the block
  float hx = 0, hy = 0;     // half sizes along ax, ay
  Vector2f corner(float sx, float sy) const { return centre + sx * hx * ax + sy * hy * ay; }
};

// One facade: origin corner, unit direction along it, its length and outward normal.
struct Face {
  Vector2f origin, along, out;
  float length;
  bool street;
};

std::vector<Face> faces_of(const Footprint& f) {
  // Counter-clockwise from the street side (-ay).
  return {{f.corner(-1, -1), f.ax, -f.ay, 2 * f.hx, true},
          {f.corner(1, -1), f.ay, f.ax, 2 * f.hy, false},
          {f.corner(1, 1), -f.ax, f.ay, 2 * f.hx, false},
          {f.corner(-1, 1), -f.ay, -f.ax, 2 * f.hy, false}};
}

void facade_quad(TriangleMesh& mesh, const Face& face, float s0, float s1, float z0, float z1,
                 float offset, const Surface& surf) {
  const Vector2f a = face.origin + s0 * face.along + offset * face.out;
  const Vector2f b = face.origin + s1 * face.along + offset * face.out;
  mesh.add_quad(at(a, z0), at(b, z0), at(b, z1), at(a, z1), surf);
}

struct BuildingLook {
  Material wall;
  Vector3f wall_tint, roof_tint, frame_tint;
  float floor_height;
  float window_spacing, window_width, window_height;
  bool glass;
};

void add_walls(TriangleMesh& mesh, const Footprint& f, float z0, float z1, const Surface& s) {
  for (const auto& face : faces_of(f)) facade_quad(mesh, face, 0, face.length, z0, z1, 0, s);
}

void add_windows(BuildContext& ctx, const Footprint& f, float base, float height,
                 const BuildingLook& look, bool shop_ground_floor, std::uint32_t id) {
  const Surface glass = surface(Material::glass, {0.05f, 0.07f, 0.09f}, id);
  const Surface frame = surface(look.glass ? Material::plaster : look.wall, look.frame_tint, id);
  const Surface door = surface(Material::door, {0.2f, 0.12f, 0.07f}, id);
  const int floors = std::max(1, int(height / look.floor_height));
  for (const auto& face : faces_of(f)) {
    if (look.glass) {
      // Curtain wall: glass with an opaque spandrel band at every floor slab.
      facade_quad(ctx.mesh, face, 0, face.length, base, base + height, 0.03f, glass);
      for (int k = 1; k < floors; ++k) {
        const float z = base + k * look.floor_height;
        facade_quad(ctx.mesh, face, 0, face.length, z - 0.45f, z + 0.45f, 0.06f, frame);
      }
      for (float s = 0; s <= face.length + 1e-3f; s += std::max(face.length / std::max(1.f, std::round(face.length / 6.f)), 1.f))
        facade_quad(ctx.mesh, face, std::max(0.f, s - 0.15f), std::min(face.length, s + 0.15f),
                    base, base + height, 0.07f, frame);
      continue;
    }
    const int cols = int((face.length - 1.2f) / look.window_spacing);
    if (cols <= 0) continue;
    const float first = 0.5f * (face.length - (cols - 1) * look.window_spacing);
    for (int fl = 0; fl < floors; ++fl) {
      const float z0 = base + fl * look.floor_height;
      if (fl == 0 && face.street) {
        if (shop_ground_floor) {
          // Shop front: a band of large windows and a door.
          facade_quad(ctx.mesh, face, 0.6f, face.length - 0.6f, z0 + 0.4f, z0 + 2.8f, 0.04f, glass);
          facade_quad(ctx.mesh, face, 0.6f, face.length - 0.6f, z0 + 2.9f, z0 + 3.4f, 0.06f,
                      surface(Material::sign_face, pick(ctx.rng, {{0.6f, 0.1f, 0.1f}, {0.1f, 0.2f, 0.5f},
                                                                    {0.7f, 0.6f, 0.2f}, {0.15f, 0.4f, 0.15f}}), id));
          const float d = face.length * float(ctx.rng.uniform(0.2, 0.8));
          facade_quad(ctx.mesh, face, d - 0.8f, d + 0.8f, z0, z0 + 2.5f, 0.06f, door);
          continue;
        }
        const float d = face.length * 0.5f + (cols % 2 ? 0.5f * look.window_spacing : 0.f);
        facade_quad(ctx.mesh, face, d - 0.55f, d + 0.55f, z0, z0 + 2.2f, 0.05f, door);
      }
      for (int c = 0; c < cols; ++c) {
        const float s = first + c * look.window_spacing;
        if (fl == 0 && face.street && std::abs(s - (face.length * 0.5f + (cols % 2 ? 0.5f * look.window_spacing : 0.f))) < 1.0f)
          continue;  // the door is there
        const float w = 0.5f * look.window_width;
        const float wz0 = z0 + 0.9f, wz1 = std::min(z0 + 0.9f + look.window_height, z0 + look.floor_height - 0.3f);
        facade_quad(ctx.mesh, face, s - w - 0.08f, s + w + 0.08f, wz0 - 0.08f, wz1 + 0.08f, 0.03f, frame);
        // Panes differ a little (curtains, blinds, reflections of the room).
        Surface pane = glass;
        pane.tint = glass.tint * float(ctx.rng.uniform(0.6, 1.8));
        if (ctx.rng.chance(0.15)) pane.tint = Vector3f(0.35f, 0.32f, 0.26f);  // drawn curtain
        facade_quad(ctx.mesh, face, s - w, s + w, wz0, wz1, 0.05f, pane);
      }
    }
  }
}

void add_flat_roof(BuildContext& ctx, const Footprint& f, float top, const BuildingLook& look,
                   std::uint32_t id) {
  const Surface roof = surface(Material::roof_flat, look.roof_tint, id);
  const Surface parapet = surface(look.wall, look.wall_tint * 0.9f, id);
  ctx.mesh.add_quad(at(f.corner(-1, -1), top), at(f.corner(1, -1), top), at(f.corner(1, 1), top),
                    at(f.corner(-1, 1), top), roof);
  // Parapet: thin boxes on the four edges.
  const float yaw = yaw_of(f.ax);
  const float t = 0.25f, h = float(ctx.rng.uniform(0.5, 1.1));
  ctx.mesh.add_box(f.centre - (f.hy - t / 2) * f.ay, top, {2 * f.hx, t, h}, yaw, parapet);
  ctx.mesh.add_box(f.centre + (f.hy - t / 2) * f.ay, top, {2 * f.hx, t, h}, yaw, parapet);
  ctx.mesh.add_box(f.centre - (f.hx - t / 2) * f.ax, top, {t, 2 * f.hy, h}, yaw, parapet);
  ctx.mesh.add_box(f.centre + (f.hx - t / 2) * f.ax, top, {t, 2 * f.hy, h}, yaw, parapet);
  // Rooftop units and a water tank.
  const Surface unit = surface(Material::metal, {0.45f, 0.45f, 0.45f}, id);
  const int units = ctx.rng.integer(0, 3);
  for (int k = 0; k < units; ++k) {
    const Vector2f p = f.centre + float(ctx.rng.uniform(-0.6, 0.6)) * f.hx * f.ax +
                       float(ctx.rng.uniform(-0.6, 0.6)) * f.hy * f.ay;
    ctx.mesh.add_box(p, top, {float(ctx.rng.uniform(1.5, 4)), float(ctx.rng.uniform(1.5, 3)),
                              float(ctx.rng.uniform(1, 2.5))}, yaw, unit);
  }
  if (ctx.rng.chance(0.25)) {
    const Vector2f p = f.centre + 0.5f * f.hx * f.ax;
    ctx.mesh.add_prism(p, top, top + 4.f, 1.5f, 10, surface(Material::metal, {0.35f, 0.25f, 0.18f}, id));
  }
}

// Returns the highest point of the roof.
float add_gable_roof(BuildContext& ctx, const Footprint& f, float eave, float pitch,
                     const BuildingLook& look, std::uint32_t id) {
  // Ridge along the longer axis.
  Footprint r = f;
  if (f.hy > f.hx) r.ax = f.ay, r.ay = -f.ax, r.hx = f.hy, r.hy = f.hx;
  const float over = 0.4f;
  const float rise = r.hy * std::tan(pitch);
  const Surface roof = surface(Material::roof_tiles, look.roof_tint, id);
  const Surface wall = surface(look.wall, look.wall_tint, id);
  auto p = [&](float sx, float sy, float z) {
    return at(r.centre + sx * r.ax + sy * r.ay, z);
  };
  const float X = r.hx + over, Y = r.hy + over, ze = eave - over * std::tan(pitch);
  ctx.mesh.add_quad(p(-X, -Y, ze), p(X, -Y, ze), p(X, 0, eave + rise), p(-X, 0, eave + rise), roof);
  ctx.mesh.add_quad(p(-X, Y, ze), p(X, Y, ze), p(X, 0, eave + rise), p(-X, 0, eave + rise), roof);
  ctx.mesh.add_triangle(p(-r.hx, -r.hy, eave), p(-r.hx, r.hy, eave), p(-r.hx, 0, eave + rise), wall);
  ctx.mesh.add_triangle(p(r.hx, -r.hy, eave), p(r.hx, r.hy, eave), p(r.hx, 0, eave + rise), wall);
  if (ctx.rng.chance(0.5)) {
    const Vector2f c = r.centre + float(ctx.rng.uniform(-0.6, 0.6)) * r.hx * r.ax + 0.4f * r.hy * r.ay;
    ctx.mesh.add_box(c, eave, {0.7f, 0.7f, rise + 1.0f}, yaw_of(r.ax),
                     surface(Material::brick, {0.35f, 0.15f, 0.1f}, id));
  }
  return eave + rise + 1.0f;
}

// Returns the height of the building's highest point.
float add_building(BuildContext& ctx, const Footprint& f, float height, std::uint32_t id) {
  const WorldStyle& st = ctx.style;
  Rng& rng = ctx.rng;
  BuildingLook look;
  look.wall_tint = pick(rng, st.wall_colours);
  look.roof_tint = pick(rng, st.roof_colours);
  look.frame_tint = rng.chance(0.5) ? Vector3f(0.7f, 0.7f, 0.68f) : Vector3f(look.wall_tint * 0.6f);
  look.glass = st.glass_facades && rng.chance(0.7);
  look.wall = look.glass ? Material::glass
              : (st.buildings == BuildingKind::shop_row || rng.chance(0.3)) ? Material::brick
                                                                            : Material::plaster;
  if (look.glass) look.wall_tint = pick(rng, st.wall_colours);
  look.floor_height = st.buildings == BuildingKind::house || st.buildings == BuildingKind::farm
                          ? 2.8f : float(rng.uniform(3.2, 3.8));
  look.window_spacing = float(rng.uniform(2.2, 3.6));
  look.window_width = std::min(look.window_spacing - 0.6f, float(rng.uniform(1.0, 1.8)));
  look.window_height = float(rng.uniform(1.3, 1.9));

  const Surface wall = surface(look.wall, look.wall_tint, id);
  switch (st.buildings) {
    case BuildingKind::tower:
    case BuildingKind::midrise:
    case BuildingKind::shop_row: {
      const bool shop = st.buildings != BuildingKind::tower || rng.chance(0.5);
      if (look.glass) {
        // A stone podium with shops, the glass tower above.
        const Surface podium = surface(Material::stone, Vector3f(0.45f, 0.43f, 0.4f), id);
        add_walls(ctx.mesh, f, 0, 4.5f, podium);
        BuildingLook base = look;
        base.glass = false, base.wall = Material::stone;
        add_windows(ctx, f, 0, 4.4f, base, true, id);
        add_walls(ctx.mesh, f, 4.5f, height, wall);
        add_windows(ctx, f, 4.5f, height - 4.5f, look, false, id);
      } else {
        add_walls(ctx.mesh, f, 0, height, wall);
        add_windows(ctx, f, 0, height, look, shop, id);
      }
      add_flat_roof(ctx, f, height, look, id);
      return height + 4.f;  // parapet, rooftop units and tanks
    }
    case BuildingKind::house: {
      const float eave = height < 5.f ? 2.9f : 5.7f;
      add_walls(ctx.mesh, f, 0, eave, wall);
      add_windows(ctx, f, 0, eave, look, false, id);
      return add_gable_roof(ctx, f, eave, float(rng.uniform(25, 40) * M_PI / 180), look, id);
    }
    case BuildingKind::farm: {
      if (rng.chance(0.25)) {  // silo
        const float r = float(rng.uniform(2, 3));
        ctx.mesh.add_prism(f.centre, 0, height + 6.f, r, 12,
                           surface(Material::metal, {0.55f, 0.55f, 0.52f}, id));
        return height + 6.f;
      }
      const float eave = std::max(3.f, height - 2.f);
      add_walls(ctx.mesh, f, 0, eave, wall);
      // Barn door on the street side.
      const auto faces = faces_of(f);
      facade_quad(ctx.mesh, faces[0], faces[0].length * 0.5f - 1.8f, faces[0].length * 0.5f + 1.8f, 0,
                  std::min(3.5f, eave - 0.3f), 0.05f, surface(Material::door, {0.3f, 0.2f, 0.12f}, id));
      look.window_spacing = 4.f;
      look.window_height = 1.0f;
      add_windows(ctx, f, 0, std::min(eave, 2.9f), look, false, id);
      return add_gable_roof(ctx, f, eave, float(rng.uniform(25, 35) * M_PI / 180), look, id);
    }
  }
  return height;
}

// A fence or hedge along a parcel's front, with a gap for the entrance.
void add_front_fence(BuildContext& ctx, const Vector2f& a, const Vector2f& b, std::uint32_t id) {
  const Vector2f d = b - a;
  const float len = d.norm();
  if (len < 2.f) return;
  const Vector2f u = d / len;
  const float gap0 = len * 0.5f - 1.6f, gap1 = len * 0.5f + 1.6f;
  // A hedge, a low stone wall or a fence with posts.
  const double kind = ctx.rng.uniform();
  const bool hedge = kind < 0.35, wall = !hedge && kind < 0.6;
  const Surface surf = hedge  ? surface(Material::foliage, {0.08f, 0.2f, 0.05f}, id)
                       : wall ? surface(Material::stone, pick(ctx.rng, {{0.45f, 0.42f, 0.38f}, {0.5f, 0.4f, 0.3f}}), id)
                              : surface(Material::metal, ctx.rng.chance(0.5) ? Vector3f(0.7f, 0.7f, 0.68f)
                                                                             : Vector3f(0.3f, 0.2f, 0.12f), id);
  const float h = hedge ? 1.2f : wall ? 0.9f : 1.0f, t = hedge ? 0.7f : wall ? 0.3f : 0.06f;
  for (auto [s0, s1] : {std::pair{0.f, gap0}, std::pair{gap1, len}}) {
    if (s1 - s0 < 0.5f) continue;
    const Vector2f c = a + 0.5f * (s0 + s1) * u;
    ctx.mesh.add_box(c, 0, {s1 - s0, t, h}, yaw_of(u), surf);
    if (!hedge && !wall)
      for (float s = s0; s <= s1; s += 2.5f)
        ctx.mesh.add_box(a + s * u, 0, {0.1f, 0.1f, h + 0.15f}, yaw_of(u), surf);
  }
}

}  // namespace

void build_buildings(BuildContext& ctx, const IntersectionScene& scene, const std::vector<Sector>& sectors) {
  const WorldStyle& st = ctx.style;
  const float walk = st.sidewalk_width > 0 ? st.sidewalk_width : 1.0f;
  const bool parcels = st.buildings == BuildingKind::house;
  for (const auto& sec : sectors) {
    struct Line {
      Vector2f u, n, t;  // direction, into the block, tangent point
      float front;       // distance of the lot edge from the curb line
      float pos;
    };
    Line lines[2] = {{sec.ua, sec.na, sec.ta, walk, sec.ta.dot(sec.ua) + 1.f},
                     {sec.ub, sec.mb, sec.tb, walk, sec.tb.dot(sec.ub) + 1.f}};
    bool active[2] = {true, true};
    while (active[0] || active[1]) {
      for (int li = 0; li < 2; ++li) {
        if (!active[li]) continue;
        Line& L = lines[li];
        float width = float(ctx.rng.uniform(st.frontage_min, st.frontage_max));
        const float gap = float(ctx.rng.uniform(0, st.building_gap_max));
        const float depth = float(ctx.rng.uniform(st.depth_min, st.depth_max));
        const float setback = float(ctx.rng.uniform(st.setback_min, st.setback_max));
        const float s0 = L.pos;
        L.pos += width + gap;
        if (L.pos > kFar - 5.f) active[li] = false;
        if (!ctx.rng.chance(st.building_fill)) continue;
        // The line's points are (s along u from the projection of the tangent point).
        const Vector2f base = L.t - L.t.dot(L.u) * L.u;  // the foot of the line at s = 0
        const float front = L.front + setback;
        Footprint f;
        f.ax = L.u, f.ay = L.n;
        f.hx = 0.5f * width, f.hy = 0.5f * depth;
        f.centre = base + (s0 + f.hx) * L.u + (front + f.hy) * L.n;
        ObjectBox box{f.centre, {width, depth, 10.f}, yaw_of(L.u), 0, 0};
        auto fits = [&] {
          for (float sx : {-1.f, 1.f})
            for (float sy : {-1.f, 1.f})
              if (!sec.in_lot(f.corner(sx, sy), 0.2f)) return false;
          return ctx.footprints.free(box, parcels ? 1.5f : 0.2f);
        };
        if (!fits()) {
          // Near the block corner a narrower, shallower building often still fits.
          width *= 0.6f;
          f.hx *= 0.6f, f.hy *= 0.75f;
          f.centre = base + (s0 + f.hx) * L.u + (front + f.hy) * L.n;
          box = ObjectBox{f.centre, {2 * f.hx, 2 * f.hy, 10.f}, yaw_of(L.u), 0, 0};
          if (width < st.frontage_min * 0.5f || !fits()) continue;
        }
        const std::uint32_t id = ctx.new_object();
        box.object = id;
        float h = float(ctx.rng.uniform(st.building_height_min, st.building_height_max));
        // Taller buildings towards the corner in towns (closer to the centre).
        if (st.buildings == BuildingKind::tower && (f.centre.norm() < 45.f) && ctx.rng.chance(0.5)) h *= 1.2f;
        box.size.z() = add_building(ctx, f, h, id);
        ctx.footprints.add(box);
        if (parcels && ctx.rng.chance(st.fence_prob)) {
          const Vector2f a = base + s0 * L.u + (L.front + 0.4f) * L.n;
          const Vector2f b = base + (s0 + width) * L.u + (L.front + 0.4f) * L.n;
          if (sec.in_lot(a, 0.1f) && sec.in_lot(b, 0.1f)) add_front_fence(ctx, a, b, ctx.new_object());
        }
        if ((parcels || st.buildings == BuildingKind::farm) && ctx.rng.chance(0.45)) {
          // A car in the driveway, between the fence and the house.
          const Vector2f p = base + (s0 + width * 0.5f) * L.u + (L.front + 0.8f + setback * 0.5f) * L.n;
          if (setback > 5.5f) {
            ObjectBox car = vehicle_box(VehicleKind::car, p, yaw_of(L.n));
            car.base_z = st.curb_height;
            if (sec.in_lot(car.centre, 2.f) && ctx.footprints.free(car, 0.3f)) {
              car.object = ctx.new_object();
              add_vehicle(ctx.mesh, ctx.rng.chance(0.3) ? VehicleKind::suv : VehicleKind::car, car,
                          random_vehicle_colour(ctx.rng), car.object);
              ctx.footprints.add(car);
            }
          }
        }
      }
    }
  }
  (void)scene;
}

}  // namespace trafficloc::sim::detail
