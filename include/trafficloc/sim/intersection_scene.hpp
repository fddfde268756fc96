#pragma once
// A procedural intersection: the 3D world model (triangle mesh) of one junction drawn from a
// world style and a seed. The static world is seen by both the map drive and the cameras;
// "map-only" objects (parked vehicles that left) are only in the map; moving vehicles and
// pedestrians are only in the images and change with the capture time.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/sim/mesh.hpp"
#include "trafficloc/sim/world_style.hpp"

namespace trafficloc::sim {

// One road leaving the junction. Traffic drives on the right: the inbound lanes lie on the
// arm's left side (lateral coordinate > 0 along `normal`).
struct RoadArm {
  Eigen::Vector2f direction = {1, 0};  // unit, pointing away from the centre
  Eigen::Vector2f normal = {0, 1};     // left of direction
  int lanes_in = 1, lanes_out = 1;
  float lane_width = 3.5f;
  float median = 0.f;       // width of the raised median, 0 = none
  float parking = 0.f;      // width of the parking strip on each side, 0 = none
  float half_width = 0.f;   // centre line to curb
  float entry = 0.f;        // distance from the centre where the straight road begins
};

// An object's oriented box on the ground (for tests and placement): centre, size, yaw.
struct ObjectBox {
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  Eigen::Vector3f size = Eigen::Vector3f::Zero();  // length, width, height
  float yaw = 0.f;
  float base_z = 0.f;
  std::uint32_t object = 0;
  bool contains(const Eigen::Vector3f& p, float margin = 0.f) const;
};

struct IntersectionScene {
  WorldStyle style;
  std::uint64_t seed = 0;
  std::vector<RoadArm> arms;  // sorted counter-clockwise
  bool plaza = false;
  float island_radius = 0.f;
  Eigen::Vector3f sun_direction = {0.3f, 0.3f, 0.9f};  // unit, towards the sun

  TriangleMesh static_world;
  TriangleMesh map_only;
  std::vector<ObjectBox> map_only_boxes;  // the parked vehicles of map_only

  // Moving vehicles and pedestrians at capture time `time_key` (images only). Same key, same
  // objects. `boxes`, when given, receives their boxes.
  TriangleMesh dynamic_objects(std::uint64_t time_key, std::vector<ObjectBox>* boxes = nullptr) const;

  // Footprints of static objects (buildings, poles, trees) that moving objects must avoid.
  std::vector<ObjectBox> static_boxes;
  // Structures above the road that traffic passes under but cameras must not sit in
  // (traffic signal mast arms with their signal heads).
  std::vector<ObjectBox> overhead_boxes;
};

// Builds the intersection. Same style and seed, same scene.
IntersectionScene build_intersection_scene(const WorldStyle& style, std::uint64_t seed);

}  // namespace trafficloc::sim
