#include "trafficloc/sim/mesh.hpp"

#include <array>
#include <cmath>

#include "trafficloc/sim/random.hpp"

namespace trafficloc::sim {

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles)
    triangles.emplace_back(t[0] + base, t[1] + base, t[2] + base);
  surfaces.insert(surfaces.end(), other.surfaces.begin(), other.surfaces.end());
}

void TriangleMesh::add_triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                const Eigen::Vector3f& c, const Surface& s) {
  const auto i = static_cast<std::uint32_t>(vertices.size());
  vertices.push_back(a);
  vertices.push_back(b);
  vertices.push_back(c);
  triangles.emplace_back(i, i + 1, i + 2);
  surfaces.push_back(s);
}

void TriangleMesh::add_quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                            const Eigen::Vector3f& c, const Eigen::Vector3f& d, const Surface& s) {
  const auto i = static_cast<std::uint32_t>(vertices.size());
  vertices.push_back(a);
  vertices.push_back(b);
  vertices.push_back(c);
  vertices.push_back(d);
  triangles.emplace_back(i, i + 1, i + 2);
  triangles.emplace_back(i, i + 2, i + 3);
  surfaces.push_back(s);
  surfaces.push_back(s);
}

void TriangleMesh::add_box(const Eigen::Vector2f& centre, float base_z, const Eigen::Vector3f& size,
                           float yaw, const Surface& s, bool bottom) {
  const float c = std::cos(yaw), sn = std::sin(yaw);
  const Eigen::Vector2f ax(c, sn), ay(-sn, c);
  const float hx = 0.5f * size.x(), hy = 0.5f * size.y();
  auto corner = [&](float sx, float sy, float z) {
    const Eigen::Vector2f p = centre + sx * hx * ax + sy * hy * ay;
    return Eigen::Vector3f(p.x(), p.y(), z);
  };
  const float z0 = base_z, z1 = base_z + size.z();
  const std::array<Eigen::Vector2f, 4> sgn = {Eigen::Vector2f(-1, -1), Eigen::Vector2f(1, -1),
                                              Eigen::Vector2f(1, 1), Eigen::Vector2f(-1, 1)};
  for (int k = 0; k < 4; ++k) {
    const auto& p = sgn[k];
    const auto& q = sgn[(k + 1) % 4];
    add_quad(corner(p.x(), p.y(), z0), corner(q.x(), q.y(), z0), corner(q.x(), q.y(), z1),
             corner(p.x(), p.y(), z1), s);
  }
  add_quad(corner(-1, -1, z1), corner(1, -1, z1), corner(1, 1, z1), corner(-1, 1, z1), s);
  if (bottom)
    add_quad(corner(-1, -1, z0), corner(1, -1, z0), corner(1, 1, z0), corner(-1, 1, z0), s);
}

void TriangleMesh::add_prism(const Eigen::Vector2f& centre, float z0, float z1, float radius,
                             int sides, const Surface& s) {
  std::vector<Eigen::Vector2f> ring(sides);
  for (int k = 0; k < sides; ++k) {
    const float a = 6.2831853f * (k + 0.5f) / sides;
    ring[k] = centre + radius * Eigen::Vector2f(std::cos(a), std::sin(a));
  }
  for (int k = 0; k < sides; ++k) {
    const auto& p = ring[k];
    const auto& q = ring[(k + 1) % sides];
    add_quad({p.x(), p.y(), z0}, {q.x(), q.y(), z0}, {q.x(), q.y(), z1}, {p.x(), p.y(), z1}, s);
  }
  add_convex_polygon(ring, z1, s);
}

void TriangleMesh::add_blob(const Eigen::Vector3f& centre, const Eigen::Vector3f& radii,
                            float jitter, std::uint64_t seed, const Surface& s) {
  // Octahedron subdivided twice: 32 faces per octant level -> 128 triangles.
  using V = Eigen::Vector3f;
  std::vector<std::array<V, 3>> faces;
  const V px(1, 0, 0), nx(-1, 0, 0), py(0, 1, 0), ny(0, -1, 0), pz(0, 0, 1), nz(0, 0, -1);
  faces = {{px, py, pz}, {py, nx, pz}, {nx, ny, pz}, {ny, px, pz},
           {py, px, nz}, {nx, py, nz}, {ny, nx, nz}, {px, ny, nz}};
  for (int level = 0; level < 2; ++level) {
    std::vector<std::array<V, 3>> next;
    for (const auto& f : faces) {
      const V ab = (f[0] + f[1]).normalized(), bc = (f[1] + f[2]).normalized(),
              ca = (f[2] + f[0]).normalized();
      next.push_back({f[0], ab, ca});
      next.push_back({ab, f[1], bc});
      next.push_back({ca, bc, f[2]});
      next.push_back({ab, bc, ca});
    }
    faces.swap(next);
  }
  // Jitter as a function of the direction, so shared vertices move together (watertight).
  auto displace = [&](const V& d) {
    const auto q = [](float v) { return static_cast<std::int64_t>(std::lround(v * 1000.f)); };
    const std::uint64_t h =
        derive_seed(seed, {static_cast<std::uint64_t>(q(d.x())), static_cast<std::uint64_t>(q(d.y())),
                           static_cast<std::uint64_t>(q(d.z()))});
    const float r = 1.f + jitter * (static_cast<float>(h >> 40) / 16777216.f * 2.f - 1.f);
    return V(centre + (d * r).cwiseProduct(radii));
  };
  for (const auto& f : faces) add_triangle(displace(f[0]), displace(f[1]), displace(f[2]), s);
}

void TriangleMesh::add_convex_polygon(const std::vector<Eigen::Vector2f>& points, float z,
                                      const Surface& s) {
  if (points.size() < 3) return;
  for (std::size_t k = 1; k + 1 < points.size(); ++k)
    add_triangle({points[0].x(), points[0].y(), z}, {points[k].x(), points[k].y(), z},
                 {points[k + 1].x(), points[k + 1].y(), z}, s);
}

}  // namespace trafficloc::sim
