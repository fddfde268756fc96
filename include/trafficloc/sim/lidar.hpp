#pragma once
// A rotating LiDAR on a vehicle that drives a path through the world, and the map built from
// it: scans accumulated in the world frame, cropped and voxel-downsampled.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/point_cloud.hpp"
#include "trafficloc/sim/intersection_scene.hpp"
#include "trafficloc/sim/ray_caster.hpp"

namespace trafficloc::sim {

struct LidarSettings {
  double rotation_hz = 10.0;
  double points_per_second = 224000.0;  // over all channels
  int channels = 32;
  double upper_fov_deg = 10.0, lower_fov_deg = -30.0;
  double range = 100.0;        // m
  double range_noise = 0.02;   // standard deviation along the ray (m)
  double mount_height = 1.9;   // above the road (m)
  double speed = 8.0;          // vehicle speed (m/s)
  double atmosphere_attenuation = 0.004;  // intensity *= exp(-a * range)
};

// The vehicle's path: drives into the junction on every arm and out along the next one, so
// every road is driven in both directions, up to `reach` metres from the centre.
std::vector<Eigen::Vector2f> drive_through_every_road(const IntersectionScene& scene, float reach);

struct LidarScanStats {
  std::size_t rays = 0;
  std::size_t returns = 0;   // rays that hit something in range
  std::size_t scans = 0;
  double drive_length = 0;   // m
};

// Simulates the drive and returns every return inside `crop` (world frame), with intensity from
// the surface's material, range and incidence. Same seed, same points in the same order,
// whatever `threads`.
PointCloud simulate_lidar_drive(const RayCaster& world, const std::vector<Eigen::Vector2f>& path,
                                const LidarSettings& settings, const Eigen::AlignedBox3f& crop,
                                std::uint64_t seed, int threads = 2, LidarScanStats* stats = nullptr);

}  // namespace trafficloc::sim
