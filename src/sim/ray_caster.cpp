#include "trafficloc/sim/ray_caster.hpp"

#include <embree3/rtcore.h>

#include <cstring>
#include <mutex>

#include "trafficloc/core/error.hpp"

namespace trafficloc::sim {

namespace {

// One Embree device per process. Its builder runs on the calling thread only, so the BVH (and
// with it the choice between exactly tied hits) never depends on thread scheduling.
RTCDevice shared_device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice("threads=1,set_affinity=0");
    TL_CHECK(d != nullptr, "Embree: cannot create a ray tracing device (error "
                               << int(rtcGetDeviceError(nullptr)) << ")");
    return d;
  }();
  return device;
}

}  // namespace

struct RayCaster::Impl {
  RTCScene scene = nullptr;
  std::size_t triangles = 0;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

RayCaster::RayCaster(const std::vector<const TriangleMesh*>& meshes)
    : impl_(std::make_unique<Impl>()), meshes_(meshes) {
  RTCDevice device = shared_device();
  impl_->scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh& mesh = *meshes[m];
    TL_CHECK(mesh.surfaces.size() == mesh.triangles.size(),
             "mesh " << m << " has " << mesh.surfaces.size() << " surfaces for "
                     << mesh.triangles.size() << " triangles");
    if (mesh.triangles.empty()) {
      // Keep geometry ids equal to mesh indices: attach an empty geometry.
    }
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const std::size_t nv = std::max<std::size_t>(mesh.vertices.size(), 3);
    const std::size_t nt = mesh.triangles.size();
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    std::memset(v, 0, nv * 3 * sizeof(float));
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      TL_CHECK(mesh.vertices[i].allFinite(), "mesh " << m << " has a non-finite vertex " << i);
      v[3 * i] = mesh.vertices[i].x(), v[3 * i + 1] = mesh.vertices[i].y(), v[3 * i + 2] = mesh.vertices[i].z();
    }
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), std::max<std::size_t>(nt, 1)));
    if (nt == 0) {
      idx[0] = idx[1] = idx[2] = 0;  // a degenerate triangle never hits
    }
    for (std::size_t i = 0; i < nt; ++i)
      for (int k = 0; k < 3; ++k) {
        TL_CHECK(mesh.triangles[i][k] < mesh.vertices.size(), "mesh " << m << " triangle " << i << " has a bad index");
        idx[3 * i + k] = mesh.triangles[i][k];
      }
    rtcCommitGeometry(geom);
    const unsigned id = rtcAttachGeometry(impl_->scene, geom);
    TL_CHECK(id == m, "Embree geometry id " << id << " != mesh index " << m);
    rtcReleaseGeometry(geom);
    impl_->triangles += nt;
  }
  rtcCommitScene(impl_->scene);
  TL_CHECK(rtcGetDeviceError(device) == RTC_ERROR_NONE, "Embree: scene build failed");
}

RayCaster::~RayCaster() = default;

std::size_t RayCaster::triangle_count() const { return impl_->triangles; }

RayHit RayCaster::intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_near,
                            float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = o.x(), rh.ray.org_y = o.y(), rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x(), rh.ray.dir_y = d.y(), rh.ray.dir_z = d.z();
  rh.ray.tnear = t_near, rh.ray.tfar = t_far;
  rh.ray.mask = 0xFFFFFFFFu, rh.ray.flags = 0, rh.ray.time = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  RayHit out;
  if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
    out.t = rh.ray.tfar;
    out.mesh = rh.hit.geomID;
    out.triangle = rh.hit.primID;
    out.normal = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
  }
  return out;
}

void RayCaster::intersect8(const Eigen::Vector3f* o, const Eigen::Vector3f* d, const bool* active,
                           float t_near, RayHit* hits) const {
  alignas(32) int valid[8];
  alignas(32) RTCRayHit8 rh;
  for (int i = 0; i < 8; ++i) {
    valid[i] = active[i] ? -1 : 0;
    rh.ray.org_x[i] = o[i].x(), rh.ray.org_y[i] = o[i].y(), rh.ray.org_z[i] = o[i].z();
    rh.ray.dir_x[i] = d[i].x(), rh.ray.dir_y[i] = d[i].y(), rh.ray.dir_z[i] = d[i].z();
    rh.ray.tnear[i] = t_near, rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    rh.ray.mask[i] = 0xFFFFFFFFu, rh.ray.flags[i] = 0, rh.ray.time[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect8(valid, impl_->scene, &context, &rh);
  for (int i = 0; i < 8; ++i) {
    hits[i] = RayHit{};
    if (!active[i] || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
    hits[i].t = rh.ray.tfar[i];
    hits[i].mesh = rh.hit.geomID[i];
    hits[i].triangle = rh.hit.primID[i];
    hits[i].normal = {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]};
  }
}

bool RayCaster::occluded(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_near,
                         float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = o.x(), ray.org_y = o.y(), ray.org_z = o.z();
  ray.dir_x = d.x(), ray.dir_y = d.y(), ray.dir_z = d.z();
  ray.tnear = t_near, ray.tfar = t_far;
  ray.mask = 0xFFFFFFFFu, ray.flags = 0, ray.time = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0;
}

void RayCaster::occluded8(const Eigen::Vector3f* o, const Eigen::Vector3f* d, const bool* active,
                          float t_near, bool* blocked) const {
  alignas(32) int valid[8];
  alignas(32) RTCRay8 ray;
  for (int i = 0; i < 8; ++i) {
    valid[i] = active[i] ? -1 : 0;
    ray.org_x[i] = o[i].x(), ray.org_y[i] = o[i].y(), ray.org_z[i] = o[i].z();
    ray.dir_x[i] = d[i].x(), ray.dir_y[i] = d[i].y(), ray.dir_z[i] = d[i].z();
    ray.tnear[i] = t_near, ray.tfar[i] = std::numeric_limits<float>::infinity();
    ray.mask[i] = 0xFFFFFFFFu, ray.flags[i] = 0, ray.time[i] = 0;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded8(valid, impl_->scene, &context, &ray);
  for (int i = 0; i < 8; ++i) blocked[i] = active[i] && ray.tfar[i] < 0;
}

}  // namespace trafficloc::sim
