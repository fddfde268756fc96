#pragma once
// Ray casting against triangle meshes (Embree underneath; no Embree type leaks out). Built once,
// then queried from any number of threads. Results do not depend on the calling thread.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "trafficloc/sim/mesh.hpp"

namespace trafficloc::sim {

struct RayHit {
  float t = std::numeric_limits<float>::infinity();  // distance along the (unit) direction
  std::uint32_t mesh = 0, triangle = 0;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // geometric normal, not normalised
  bool hit() const { return t < std::numeric_limits<float>::infinity(); }
};

class RayCaster {
 public:
  // The meshes must outlive the caster (their surfaces are looked up, not copied).
  explicit RayCaster(const std::vector<const TriangleMesh*>& meshes);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  RayHit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                   float t_near = 0.f, float t_far = std::numeric_limits<float>::infinity()) const;
  // Eight rays at once (faster for coherent rays). `active` may switch lanes off.
  void intersect8(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions,
                  const bool* active, float t_near, RayHit* hits) const;
  bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near = 0.f,
                float t_far = std::numeric_limits<float>::infinity()) const;
  void occluded8(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions,
                 const bool* active, float t_near, bool* blocked) const;

  const Surface& surface(const RayHit& hit) const { return meshes_[hit.mesh]->surfaces[hit.triangle]; }
  std::size_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<const TriangleMesh*> meshes_;
};

}  // namespace trafficloc::sim
