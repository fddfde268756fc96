#pragma once
// A triangle mesh with a surface description per triangle: the world model that both the LiDAR
// and the camera renderer ray-trace. Builders add the primitives scenes are made of.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/sim/material.hpp"

namespace trafficloc::sim {

struct Surface {
  Material material = Material::plaster;
  Eigen::Vector3f tint = Eigen::Vector3f::Constant(0.5f);  // linear albedo, 0..1
  std::uint32_t object = 0;  // id of the object the triangle belongs to (0 = ground)
};

class TriangleMesh {
 public:
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Matrix<std::uint32_t, 3, 1>> triangles;
  std::vector<Surface> surfaces;  // one per triangle

  std::size_t triangle_count() const { return triangles.size(); }
  void append(const TriangleMesh& other);

  void add_triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                    const Surface& s);
  // A planar quad a-b-c-d (in order around its boundary).
  void add_quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                const Eigen::Vector3f& d, const Surface& s);
  // A box standing on z = base_z, centred at (x, y), rotated by yaw about z. half = half sizes
  // along its own x, y and the full height in z. The bottom face is left out when not needed.
  void add_box(const Eigen::Vector2f& centre, float base_z, const Eigen::Vector3f& size,
               float yaw, const Surface& s, bool bottom = false);
  // A vertical prism (low-poly cylinder) of `sides` sides between z0 and z1.
  void add_prism(const Eigen::Vector2f& centre, float z0, float z1, float radius, int sides,
                 const Surface& s);
  // An ellipsoid-like blob (subdivided octahedron), each vertex pushed by `jitter` * radius
  // along its direction with a deterministic pattern from `seed` (for tree crowns, bushes).
  void add_blob(const Eigen::Vector3f& centre, const Eigen::Vector3f& radii, float jitter,
                std::uint64_t seed, const Surface& s);
  // A convex horizontal polygon at height z (fan triangulation).
  void add_convex_polygon(const std::vector<Eigen::Vector2f>& points, float z, const Surface& s);
};

}  // namespace trafficloc::sim
