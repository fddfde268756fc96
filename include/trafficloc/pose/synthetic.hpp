#pragma once
// Seeded synthetic 2D-3D matching problems for tests and benchmarks: a random camera looking at
// random 3D points, Gaussian pixel noise on the true matches, and outliers that pair a 3D point
// with a random pixel.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc {

struct SyntheticPnpOptions {
  int matches = 1000;
  double outlier_ratio = 0.5;  // fraction of matches that are wrong
  double pixel_noise = 1.0;    // standard deviation (px) of each coordinate of true matches
  double min_depth = 5.0, max_depth = 80.0;  // m, depths of the true points
  Intrinsics K = Intrinsics::from_hfov(1920, 1080, 3.14159265358979323846 / 2);
};

struct SyntheticPnpProblem {
  Intrinsics K;
  Pose T_cam_world;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint8_t> is_inlier;
};

SyntheticPnpProblem make_synthetic_pnp_problem(const SyntheticPnpOptions& options,
                                               std::uint64_t seed);

}  // namespace trafficloc
