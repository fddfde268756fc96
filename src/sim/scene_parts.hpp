#pragma once
// Internal pieces shared by the intersection builder's files: the block ("sector") geometry
// between two arms, the placement registry and the object builders.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/sim/intersection_scene.hpp"
#include "trafficloc/sim/random.hpp"

namespace trafficloc::sim::detail {

constexpr float kFar = 130.f;        // how far blocks and buildings extend along each arm (m)
constexpr float kRoadFar = 500.f;    // how far the road surfaces extend (m)

// The block between arm a and the next arm b (counter-clockwise). Line a is arm a's left curb
// (p . na = ka), line b is arm b's right curb (p . mb = kb); the block lies where both are
// larger. The block corner is rounded by a circle of radius `radius` around `corner`.
struct Sector {
  int arm_a = 0, arm_b = 0;
  Eigen::Vector2f ua, na, ub, mb;  // directions of the arms, inward normals of the lines
  float ka = 0, kb = 0;
  Eigen::Vector2f corner;          // centre of the corner circle
  float radius = 0;
  Eigen::Vector2f ta, tb;          // tangent points on line a and line b
  float arc_from = 0, arc_sweep = 0;  // angles of the corner arc, from ta to tb
  std::vector<Eigen::Vector2f> lot;   // convex polygon of the block behind the sidewalk

  Eigen::Vector2f arc_point(float t, float r) const;  // t in [0, 1]
  bool in_lot(const Eigen::Vector2f& p, float margin = 0.f) const;
};

Sector make_sector(const RoadArm& a, const RoadArm& b, int ia, int ib, float radius,
                   float sidewalk);

// Footprints already used, to keep objects from overlapping.
class Footprints {
 public:
  bool free(const ObjectBox& b, float margin = 0.3f) const;
  void add(const ObjectBox& b) { boxes_.push_back(b); }
  const std::vector<ObjectBox>& boxes() const { return boxes_; }

 private:
  std::vector<ObjectBox> boxes_;
};

struct BuildContext {
  const WorldStyle& style;
  Rng& rng;
  TriangleMesh& mesh;
  Footprints& footprints;
  std::vector<ObjectBox>& overhead;  // structures over the road (signal mast arms)
  std::uint32_t next_object = 1;
  std::uint32_t new_object() { return next_object++; }
};

Surface surface(Material m, const Eigen::Vector3f& tint, std::uint32_t object);
Eigen::Vector3f pick(Rng& rng, const std::vector<Eigen::Vector3f>& colours);
float yaw_of(const Eigen::Vector2f& d);

// Roads, markings, sidewalks, curbs, lots, medians, the plaza island.
void build_roads(BuildContext& ctx, const IntersectionScene& scene, const std::vector<Sector>& sectors);
// Buildings along the frontages of every block.
void build_buildings(BuildContext& ctx, const IntersectionScene& scene, const std::vector<Sector>& sectors);
// Trees, bushes, lamps, traffic lights, signs, fences, bus stops.
void build_street_furniture(BuildContext& ctx, const IntersectionScene& scene,
                            const std::vector<Sector>& sectors);

// Objects: one building per call, vehicles, pedestrians, trees.
void add_tree(TriangleMesh& mesh, const Eigen::Vector2f& p, float base_z, float height, Rng& rng,
              std::uint32_t object);
void add_bush(TriangleMesh& mesh, const Eigen::Vector2f& p, float base_z, float size, Rng& rng,
              std::uint32_t object);

enum class VehicleKind { car, suv, van, bus, truck };
ObjectBox vehicle_box(VehicleKind kind, const Eigen::Vector2f& centre, float yaw);
void add_vehicle(TriangleMesh& mesh, VehicleKind kind, const ObjectBox& box,
                 const Eigen::Vector3f& colour, std::uint32_t object);
ObjectBox pedestrian_box(const Eigen::Vector2f& centre, float yaw, float base_z);
void add_pedestrian(TriangleMesh& mesh, const ObjectBox& box, Rng& rng, std::uint32_t object);
Eigen::Vector3f random_vehicle_colour(Rng& rng);

}  // namespace trafficloc::sim::detail
