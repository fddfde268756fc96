// The intersection layout (arms, blocks, sun) and the traffic: parked, map-only and moving
// vehicles and pedestrians.
#include "trafficloc/sim/intersection_scene.hpp"

#include <algorithm>
#include <Eigen/LU>
#include <array>
#include <cmath>

#include "scene_parts.hpp"
#include "trafficloc/core/error.hpp"

namespace trafficloc::sim {

using Eigen::Vector2f;
using Eigen::Vector3f;

bool ObjectBox::contains(const Vector3f& p, float margin) const {
  const Vector2f d = p.head<2>() - centre;
  const float c = std::cos(yaw), s = std::sin(yaw);
  const float lx = c * d.x() + s * d.y(), ly = -s * d.x() + c * d.y();
  return std::abs(lx) <= 0.5f * size.x() + margin && std::abs(ly) <= 0.5f * size.y() + margin &&
         p.z() >= base_z - margin && p.z() <= base_z + size.z() + margin;
}

namespace detail {

Vector2f Sector::arc_point(float t, float r) const {
  const float a = arc_from + t * arc_sweep;
  return corner + r * Vector2f(std::cos(a), std::sin(a));
}

bool Sector::in_lot(const Vector2f& p, float margin) const {
  // Convex polygon, either orientation: p must be on the inner side of every edge.
  float sign = 0;
  for (std::size_t i = 0; i < lot.size(); ++i) {
    const Vector2f& a = lot[i];
    const Vector2f& b = lot[(i + 1) % lot.size()];
    const Vector2f e = b - a;
    const float len = e.norm();
    if (len < 1e-4f) continue;
    const float cross = (e.x() * (p.y() - a.y()) - e.y() * (p.x() - a.x())) / len;
    if (sign == 0) {
      // orientation from the polygon's signed area
      float area = 0;
      for (std::size_t k = 0; k < lot.size(); ++k) {
        const auto& u = lot[k];
        const auto& v = lot[(k + 1) % lot.size()];
        area += u.x() * v.y() - v.x() * u.y();
      }
      sign = area > 0 ? 1.f : -1.f;
    }
    if (sign * cross < margin) return false;
  }
  return true;
}

Sector make_sector(const RoadArm& a, const RoadArm& b, int ia, int ib, float radius,
                   float sidewalk) {
  Sector s;
  s.arm_a = ia, s.arm_b = ib;
  s.ua = a.direction, s.na = a.normal;
  s.ub = b.direction, s.mb = -b.normal;
  s.ka = a.half_width, s.kb = b.half_width;
  s.radius = radius;
  Eigen::Matrix2f m;
  m.row(0) = s.na.transpose();
  m.row(1) = s.mb.transpose();
  s.corner = m.inverse() * Vector2f(s.ka + radius, s.kb + radius);
  s.ta = s.corner - radius * s.na;
  s.tb = s.corner - radius * s.mb;
  s.arc_from = std::atan2(-s.na.y(), -s.na.x());
  float to = std::atan2(-s.mb.y(), -s.mb.x());
  float sweep = to - s.arc_from;
  while (sweep > float(M_PI)) sweep -= 2.f * float(M_PI);
  while (sweep < -float(M_PI)) sweep += 2.f * float(M_PI);
  s.arc_sweep = sweep;
  // Lot polygon: behind the sidewalk, the corner arc shrunk by the sidewalk width.
  const float rin = radius - sidewalk;
  const Vector2f ta_in = s.corner - rin * s.na, tb_in = s.corner - rin * s.mb;
  Vector2f w = s.ua + s.ub;
  w = w.norm() < 1e-3f ? Vector2f(s.na) : Vector2f(w.normalized());
  s.lot.push_back(ta_in + kFar * s.ua);
  constexpr int kArc = 8;
  for (int k = 0; k <= kArc; ++k) s.lot.push_back(s.arc_point(float(k) / kArc, rin));
  s.lot.push_back(tb_in + kFar * s.ub);
  s.lot.push_back(s.corner + 1.5f * kFar * w);
  return s;
}

bool Footprints::free(const ObjectBox& b, float margin) const {
  // Separating axis test between oriented rectangles.
  auto corners = [](const ObjectBox& o, float m) {
    const float c = std::cos(o.yaw), s = std::sin(o.yaw);
    const Vector2f ax(c, s), ay(-s, c);
    const float hx = 0.5f * o.size.x() + m, hy = 0.5f * o.size.y() + m;
    return std::array<Vector2f, 4>{o.centre - hx * ax - hy * ay, o.centre + hx * ax - hy * ay,
                                   o.centre + hx * ax + hy * ay, o.centre - hx * ax + hy * ay};
  };
  const auto cb = corners(b, margin);
  for (const auto& o : boxes_) {
    if ((o.centre - b.centre).norm() > 0.5f * (o.size.head<2>().norm() + b.size.head<2>().norm()) + 2 * margin)
      continue;
    const auto co = corners(o, 0.f);
    bool separated = false;
    for (const auto* poly : {&cb, &co}) {
      for (int i = 0; i < 2 && !separated; ++i) {
        const Vector2f e = (*poly)[i + 1] - (*poly)[i];
        const Vector2f axis(-e.y(), e.x());
        float amin = 1e30f, amax = -1e30f, bmin = 1e30f, bmax = -1e30f;
        for (const auto& p : cb) amin = std::min(amin, axis.dot(p)), amax = std::max(amax, axis.dot(p));
        for (const auto& p : co) bmin = std::min(bmin, axis.dot(p)), bmax = std::max(bmax, axis.dot(p));
        if (amax < bmin || bmax < amin) separated = true;
      }
    }
    if (!separated) return false;
  }
  return true;
}

Surface surface(Material m, const Vector3f& tint, std::uint32_t object) { return {m, tint, object}; }

Vector3f pick(Rng& rng, const std::vector<Vector3f>& colours) {
  if (colours.empty()) return Vector3f::Constant(0.5f);
  const Vector3f c = colours[rng.integer(0, int(colours.size()) - 1)];
  const float v = float(rng.uniform(0.85, 1.15));
  return (c * v).cwiseMin(1.f);
}

float yaw_of(const Vector2f& d) { return std::atan2(d.y(), d.x()); }

Vector3f random_vehicle_colour(Rng& rng) {
  static const std::vector<Vector3f> colours = {
      {0.8f, 0.8f, 0.8f},   {0.02f, 0.02f, 0.02f}, {0.3f, 0.3f, 0.32f}, {0.5f, 0.02f, 0.02f},
      {0.02f, 0.08f, 0.3f}, {0.55f, 0.55f, 0.55f}, {0.6f, 0.45f, 0.1f}, {0.05f, 0.2f, 0.08f},
      {0.7f, 0.7f, 0.65f}};
  return pick(rng, colours);
}

}  // namespace detail

namespace {

using namespace detail;

std::vector<RoadArm> make_arms(const WorldStyle& style, Rng& rng) {
  const bool t_junction = rng.chance(style.t_junction_prob);
  const float rot = float(rng.uniform(0, 2 * M_PI));
  const float skew = float(style.skew_max_deg * M_PI / 180.0);
  std::vector<float> angles;
  if (t_junction) {
    angles = {0.f, float(M_PI / 2) + float(rng.uniform(-skew, skew)),
              // the straight road bends by at least a degree, so no block is wider than 180 deg
              float(M_PI) + float(M_PI / 180) + float(rng.uniform(0, 0.3 * skew))};
  } else {
    for (int k = 0; k < 4; ++k) angles.push_back(float(k * M_PI / 2) + float(rng.uniform(-skew, skew)));
  }
  const int lanes_main = rng.integer(style.lanes_main_min, style.lanes_main_max);
  const int lanes_side = rng.integer(style.lanes_side_min, style.lanes_side_max);
  std::vector<RoadArm> arms;
  for (std::size_t k = 0; k < angles.size(); ++k) {
    RoadArm a;
    const float ang = angles[k] + rot;
    a.direction = Vector2f(std::cos(ang), std::sin(ang));
    a.normal = Vector2f(-a.direction.y(), a.direction.x());
    const bool main = (k % 2 == 0);  // arms 0 and 2 form the main road
    a.lanes_in = a.lanes_out = main ? lanes_main : lanes_side;
    a.lane_width = style.lane_width;
    a.median = main ? style.median_width : 0.f;
    a.parking = style.parking_lane ? 2.3f : 0.f;
    a.half_width = 0.5f * a.median + a.lanes_in * a.lane_width + a.parking +
                   (style.sidewalk_width > 0 ? 0.3f : 0.5f);
    arms.push_back(a);
  }
  std::sort(arms.begin(), arms.end(), [](const RoadArm& a, const RoadArm& b) {
    return yaw_of(a.direction) < yaw_of(b.direction);
  });
  for (std::size_t k = 0; k < arms.size(); ++k) {
    const Vector2f& a = arms[k].direction;
    const Vector2f& b = arms[(k + 1) % arms.size()].direction;
    float gap = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    if (gap <= 0) gap += 2.f * float(M_PI);
    TL_CHECK(gap > float(M_PI / 4) && gap < float(M_PI) - 1e-3f,
             "internal: the roads of an intersection are " << gap * 180 / M_PI << " deg apart");
  }
  return arms;
}

}  // namespace

IntersectionScene build_intersection_scene(const WorldStyle& style, std::uint64_t seed) {
  IntersectionScene scene;
  scene.style = style;
  scene.seed = seed;
  Rng rng(derive_seed(seed, {1}));
  scene.arms = make_arms(style, rng);
  const int n = int(scene.arms.size());

  const float sidewalk = style.sidewalk_width > 0 ? style.sidewalk_width : 1.0f;
  scene.plaza = rng.chance(style.plaza_prob);
  const float radius_extra = scene.plaza ? float(rng.uniform(9, 13))
                                          : float(rng.uniform(style.corner_radius_min, style.corner_radius_max));
  std::vector<Sector> sectors;
  for (int k = 0; k < n; ++k) {
    const int kb = (k + 1) % n;
    sectors.push_back(make_sector(scene.arms[k], scene.arms[kb], k, kb, sidewalk + radius_extra, sidewalk));
  }
  // Where each arm's straight road begins: past both corner arcs.
  for (int k = 0; k < n; ++k) {
    const Sector& left = sectors[k];
    const Sector& right = sectors[(k + n - 1) % n];
    scene.arms[k].entry = std::max({left.ta.dot(scene.arms[k].direction),
                                    right.tb.dot(scene.arms[k].direction), 2.f});
  }
  if (scene.plaza) {
    float clearance = 1e9f;
    for (const auto& s : sectors) clearance = std::min(clearance, s.corner.norm() - s.radius);
    for (const auto& a : scene.arms) clearance = std::min(clearance, a.entry);
    scene.island_radius = clearance - 8.f;
    if (scene.island_radius < 3.f) scene.plaza = false, scene.island_radius = 0;
  }
  const float elevation = float(rng.uniform(30, 65) * M_PI / 180), azimuth = float(rng.uniform(0, 2 * M_PI));
  scene.sun_direction = Vector3f(std::cos(elevation) * std::cos(azimuth),
                                 std::cos(elevation) * std::sin(azimuth), std::sin(elevation));

  Footprints footprints;
  BuildContext ctx{style, rng, scene.static_world, footprints, scene.overhead_boxes};
  build_roads(ctx, scene, sectors);
  build_buildings(ctx, scene, sectors);
  build_street_furniture(ctx, scene, sectors);

  // Parked vehicles along the parking strips; some of them leave before the images are taken.
  Rng park(derive_seed(seed, {2}));
  for (const auto& arm : scene.arms) {
    if (arm.parking <= 0) continue;
    for (int side = 0; side < 2; ++side) {
      const float lateral = (side == 0 ? 1.f : -1.f) * (arm.half_width - 0.3f - 0.5f * arm.parking);
      const Vector2f heading = side == 0 ? Vector2f(-arm.direction) : Vector2f(arm.direction);
      float s = arm.entry + 12.f + float(park.uniform(0, 4));
      while (s < 75.f) {
        const float step = 100.f / std::max(style.parked_per_100m, 0.1f);
        if (park.chance(0.8)) {
          const VehicleKind kind = park.chance(0.2) ? VehicleKind::suv
                                   : park.chance(0.1) ? VehicleKind::van : VehicleKind::car;
          const ObjectBox box = vehicle_box(kind, s * arm.direction + lateral * arm.normal, yaw_of(heading));
          if (footprints.free(box, 0.2f)) {
            const bool map_only = park.chance(0.3);
            ObjectBox b = box;
            b.object = ctx.new_object();
            add_vehicle(map_only ? scene.map_only : scene.static_world, kind, b,
                        random_vehicle_colour(park), b.object);
            if (map_only) scene.map_only_boxes.push_back(b);
            footprints.add(b);
          }
        }
        s += step * float(park.uniform(0.7, 1.6));
      }
    }
  }
  scene.static_boxes = footprints.boxes();
  return scene;
}

TriangleMesh IntersectionScene::dynamic_objects(std::uint64_t time_key, std::vector<ObjectBox>* boxes) const {
  using namespace detail;
  TriangleMesh mesh;
  Rng rng(derive_seed(seed, {3, time_key}));
  Footprints used;
  for (const auto& b : static_boxes) used.add(b);
  for (const auto& b : map_only_boxes) used.add(b);  // the space may still be blocked
  std::uint32_t object = 1u << 24;  // ids of moving objects never collide with static ones
  const int n = int(arms.size());
  // Vehicles in the lanes, heading in or out.
  for (int k = 0, tries = 0; k < style.moving_vehicles && tries < 200; ++tries) {
    const RoadArm& arm = arms[rng.integer(0, n - 1)];
    const bool inbound = rng.chance(0.5);
    const int lanes = inbound ? arm.lanes_in : arm.lanes_out;
    const int lane = rng.integer(0, lanes - 1);
    const float lateral = (inbound ? 1.f : -1.f) * (0.5f * arm.median + (lane + 0.5f) * arm.lane_width);
    const float s = float(rng.uniform(arm.entry + 7.f, 70.f));
    const Vector2f heading = inbound ? Vector2f(-arm.direction) : Vector2f(arm.direction);
    const double r = rng.uniform();
    const VehicleKind kind = r < 0.6 ? VehicleKind::car : r < 0.8 ? VehicleKind::suv
                             : r < 0.9 ? VehicleKind::van : r < 0.95 ? VehicleKind::bus : VehicleKind::truck;
    ObjectBox box = vehicle_box(kind, s * arm.direction + lateral * arm.normal, yaw_of(heading));
    if (!used.free(box, 0.5f)) continue;
    box.object = object++;
    add_vehicle(mesh, kind, box, random_vehicle_colour(rng), box.object);
    used.add(box);
    if (boxes) boxes->push_back(box);
    ++k;
  }
  // Pedestrians on sidewalks and crosswalks.
  const float sidewalk = style.sidewalk_width;
  for (int k = 0, tries = 0; k < style.pedestrians && tries < 300; ++tries) {
    const RoadArm& arm = arms[rng.integer(0, n - 1)];
    Vector2f p;
    float base = 0.f;
    if (sidewalk > 0 && rng.chance(0.8)) {
      const float side = rng.chance(0.5) ? 1.f : -1.f;
      const float lateral = side * (arm.half_width + float(rng.uniform(0.3, sidewalk - 0.3)));
      p = float(rng.uniform(arm.entry + 1, 60.f)) * arm.direction + lateral * arm.normal;
      base = style.curb_height;
    } else if (style.crosswalks) {
      const float lateral = float(rng.uniform(-arm.half_width + 0.5, arm.half_width - 0.5));
      p = float(arm.entry + rng.uniform(1.3, 3.7)) * arm.direction + lateral * arm.normal;
    } else {
      continue;
    }
    ObjectBox box = pedestrian_box(p, float(rng.uniform(0, 2 * M_PI)), base);
    if (!used.free(box, 0.2f)) continue;
    box.object = object++;
    add_pedestrian(mesh, box, rng, box.object);
    used.add(box);
    if (boxes) boxes->push_back(box);
    ++k;
  }
  return mesh;
}

}  // namespace trafficloc::sim
