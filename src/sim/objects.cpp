// Single objects: trees, bushes, vehicles and pedestrians.
#include <cmath>

#include "scene_parts.hpp"

namespace trafficloc::sim::detail {

using Eigen::Vector2f;
using Eigen::Vector3f;

void add_tree(TriangleMesh& mesh, const Vector2f& p, float base_z, float height, Rng& rng,
              std::uint32_t object) {
  const Surface bark = surface(Material::bark, {0.2f, 0.14f, 0.09f}, object);
  const Vector3f green(float(rng.uniform(0.05, 0.12)), float(rng.uniform(0.14, 0.25)), float(rng.uniform(0.03, 0.07)));
  const Surface leaves = surface(Material::foliage, green, object);
  const bool conifer = rng.chance(0.2);
  const float trunk_h = conifer ? 0.25f * height : float(rng.uniform(0.35, 0.5)) * height;
  mesh.add_prism(p, base_z, base_z + trunk_h + 0.5f, 0.12f + 0.02f * height, 6, bark);
  if (conifer) {
    for (int k = 0; k < 3; ++k) {
      const float z = base_z + trunk_h + k * 0.25f * height;
      const float r = (0.3f - 0.08f * k) * height;
      mesh.add_blob({p.x(), p.y(), z + 0.18f * height}, {r, r, 0.2f * height}, 0.15f, rng.next(), leaves);
    }
    return;
  }
  const float crown = height - trunk_h;
  const float r = float(rng.uniform(0.3, 0.45)) * height;
  mesh.add_blob({p.x(), p.y(), base_z + trunk_h + 0.5f * crown}, {r, r, 0.55f * crown}, 0.2f, rng.next(), leaves);
  const int extra = rng.integer(1, 3);
  for (int k = 0; k < extra; ++k) {
    const float a = float(rng.uniform(0, 2 * M_PI));
    const Vector2f q = p + 0.5f * r * Vector2f(std::cos(a), std::sin(a));
    mesh.add_blob({q.x(), q.y(), base_z + trunk_h + float(rng.uniform(0.45, 0.7)) * crown},
                  Vector3f::Constant(0.6f * r), 0.2f, rng.next(), leaves);
  }
}

void add_bush(TriangleMesh& mesh, const Vector2f& p, float base_z, float size, Rng& rng,
              std::uint32_t object) {
  const Vector3f green(float(rng.uniform(0.05, 0.1)), float(rng.uniform(0.12, 0.2)), float(rng.uniform(0.03, 0.06)));
  mesh.add_blob({p.x(), p.y(), base_z + 0.45f * size}, {size * 0.7f, size * 0.7f, size * 0.55f}, 0.25f,
                rng.next(), surface(Material::foliage, green, object));
}

ObjectBox vehicle_box(VehicleKind kind, const Vector2f& centre, float yaw) {
  ObjectBox b;
  b.centre = centre;
  b.yaw = yaw;
  switch (kind) {
    case VehicleKind::car: b.size = {4.5f, 1.85f, 1.45f}; break;
    case VehicleKind::suv: b.size = {4.8f, 1.95f, 1.75f}; break;
    case VehicleKind::van: b.size = {5.4f, 2.05f, 2.3f}; break;
    case VehicleKind::bus: b.size = {11.5f, 2.55f, 3.2f}; break;
    case VehicleKind::truck: b.size = {8.0f, 2.5f, 3.4f}; break;
  }
  return b;
}

void add_vehicle(TriangleMesh& mesh, VehicleKind kind, const ObjectBox& box, const Vector3f& colour,
                 std::uint32_t object) {
  const Surface paint = surface(Material::vehicle_paint, colour, object);
  const Surface glass = surface(Material::vehicle_glass, {0.03f, 0.035f, 0.04f}, object);
  const Surface rubber = surface(Material::rubber, {0.02f, 0.02f, 0.02f}, object);
  const Surface light = surface(Material::lamp, {0.8f, 0.75f, 0.6f}, object);
  const float c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Vector2f ax(c, s), ay(-s, c);
  const float L = box.size.x(), W = box.size.y(), H = box.size.z(), z = box.base_z;
  const float wheel = kind == VehicleKind::bus || kind == VehicleKind::truck ? 1.0f : 0.66f;
  // Wheels
  for (float sx : {-1.f, 1.f})
    for (float sy : {-1.f, 1.f}) {
      const Vector2f p = box.centre + sx * (0.5f * L - 0.9f * wheel) * ax + sy * (0.5f * W - 0.13f) * ay;
      mesh.add_box(p, z, {wheel, 0.26f, wheel}, box.yaw, rubber);
    }
  const float clearance = 0.3f * wheel;
  if (kind == VehicleKind::bus) {
    mesh.add_box(box.centre, z + clearance, {L, W, H - clearance}, box.yaw, paint);
    // Window band on both sides and the windscreen, slightly proud of the body.
    for (float sy : {-1.f, 1.f})
      mesh.add_box(box.centre + sy * 0.5f * W * ay, z + 1.3f, {L - 1.0f, 0.04f, 1.2f}, box.yaw, glass);
    mesh.add_box(box.centre + 0.5f * L * ax, z + 1.0f, {0.04f, W - 0.3f, 1.6f}, box.yaw, glass);
    return;
  }
  if (kind == VehicleKind::truck) {
    const float cab = 2.2f;
    mesh.add_box(box.centre + (0.5f * L - 0.5f * cab) * ax, z + clearance, {cab, W, 2.8f - clearance}, box.yaw, paint);
    mesh.add_box(box.centre + 0.5f * L * ax, z + 1.5f, {0.04f, W - 0.3f, 1.0f}, box.yaw, glass);
    mesh.add_box(box.centre - 0.5f * cab * ax, z + 1.0f, {L - cab - 0.2f, W, H - 1.0f}, box.yaw,
                 surface(Material::metal, {0.7f, 0.7f, 0.7f}, object));
    return;
  }
  const float body_h = kind == VehicleKind::van ? H - 0.45f : 0.55f * H;
  mesh.add_box(box.centre, z + clearance, {L, W, body_h - clearance + 0.2f}, box.yaw, paint);
  // Cabin: glass house with a painted roof.
  const float cabin_len = kind == VehicleKind::van ? L * 0.8f : L * (kind == VehicleKind::suv ? 0.62f : 0.5f);
  const Vector2f cabin_c = box.centre - (kind == VehicleKind::van ? 0.1f * L : 0.06f * L) * ax;
  const float cabin_z = z + body_h + 0.2f;
  mesh.add_box(cabin_c, cabin_z - 0.01f, {cabin_len, W - 0.16f, H - body_h - 0.28f}, box.yaw, glass);
  mesh.add_box(cabin_c, H + z - 0.1f, {cabin_len - 0.1f, W - 0.2f, 0.08f}, box.yaw, paint);
  // Head lights
  for (float sy : {-1.f, 1.f})
    mesh.add_box(box.centre + (0.5f * L) * ax + sy * 0.35f * W * ay, z + body_h - 0.2f, {0.04f, 0.35f, 0.14f},
                 box.yaw, light);
}

ObjectBox pedestrian_box(const Vector2f& centre, float yaw, float base_z) {
  ObjectBox b;
  b.centre = centre;
  b.yaw = yaw;
  b.base_z = base_z;
  b.size = {0.45f, 0.55f, 1.8f};
  return b;
}

void add_pedestrian(TriangleMesh& mesh, const ObjectBox& box, Rng& rng, std::uint32_t object) {
  const float c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Vector2f ax(c, s), ay(-s, c);
  const float h = float(rng.uniform(1.55, 1.9)), z = box.base_z;
  const Surface legs = surface(Material::cloth, pick(rng, {{0.05f, 0.06f, 0.12f}, {0.1f, 0.1f, 0.1f}, {0.3f, 0.25f, 0.2f}}), object);
  const Surface top = surface(Material::cloth, pick(rng, {{0.6f, 0.1f, 0.1f}, {0.1f, 0.2f, 0.5f}, {0.8f, 0.8f, 0.75f},
                                                          {0.1f, 0.1f, 0.1f}, {0.2f, 0.4f, 0.2f}, {0.7f, 0.6f, 0.2f}}), object);
  const Surface skin = surface(Material::skin, pick(rng, {{0.6f, 0.42f, 0.32f}, {0.35f, 0.22f, 0.15f}, {0.5f, 0.35f, 0.25f}}), object);
  const float stride = float(rng.uniform(-0.15, 0.15));
  for (float sy : {-1.f, 1.f})
    mesh.add_box(box.centre + sy * 0.1f * ay + sy * stride * ax, z, {0.15f, 0.14f, 0.47f * h}, box.yaw, legs);
  mesh.add_box(box.centre, z + 0.47f * h, {0.24f, 0.42f, 0.34f * h}, box.yaw, top);
  for (float sy : {-1.f, 1.f})
    mesh.add_box(box.centre + sy * 0.25f * ay, z + 0.5f * h, {0.1f, 0.09f, 0.3f * h}, box.yaw, top);
  mesh.add_blob({box.centre.x(), box.centre.y(), z + 0.9f * h}, {0.1f, 0.09f, 0.12f}, 0.05f, rng.next(), skin);
}

}  // namespace trafficloc::sim::detail
