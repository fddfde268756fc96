#include "trafficloc/pose/synthetic.hpp"

#include <random>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

SyntheticPnpProblem make_synthetic_pnp_problem(const SyntheticPnpOptions& o, std::uint64_t seed) {
  TL_CHECK(o.matches > 0 && o.outlier_ratio >= 0 && o.outlier_ratio <= 1 && o.pixel_noise >= 0 &&
               o.min_depth > 0 && o.min_depth <= o.max_depth && o.K.valid(),
           "make_synthetic_pnp_problem: invalid options");
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SyntheticPnpProblem p;
  p.K = o.K;
  // A uniformly random rotation (normalised Gaussian quaternion) and a camera centre within
  // 100 m of the origin.
  const Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  p.T_cam_world.R = q.normalized().toRotationMatrix();
  const Eigen::Vector3d centre(100 * (unit(rng) - 0.5), 100 * (unit(rng) - 0.5),
                               10 * unit(rng));
  p.T_cam_world.t = -p.T_cam_world.R * centre;
  const Pose T_world_cam = p.T_cam_world.inverse();

  const int outliers = static_cast<int>(std::lround(o.outlier_ratio * o.matches));
  auto random_pixel = [&] {
    return Eigen::Vector2d(unit(rng) * o.K.width - 0.5, unit(rng) * o.K.height - 0.5);
  };
  auto back_project = [&](const Eigen::Vector2d& px, double depth) {
    const Eigen::Vector3d x_cam((px.x() - o.K.cx) / o.K.fx * depth,
                                (px.y() - o.K.cy) / o.K.fy * depth, depth);
    return T_world_cam * x_cam;
  };
  for (int i = 0; i < o.matches; ++i) {
    const Eigen::Vector2d px = random_pixel();
    const double depth = o.min_depth + (o.max_depth - o.min_depth) * unit(rng);
    const Eigen::Vector3d X = back_project(px, depth);
    const bool inlier = i >= outliers;
    p.points.push_back(X);
    p.pixels.push_back(inlier ? Eigen::Vector2d(px + o.pixel_noise *
                                                         Eigen::Vector2d(gauss(rng), gauss(rng)))
                              : random_pixel());
    p.is_inlier.push_back(inlier);
  }
  // Shuffle so that outliers are not the first matches.
  for (int i = o.matches - 1; i > 0; --i) {
    const int j = std::uniform_int_distribution<int>(0, i)(rng);
    std::swap(p.points[i], p.points[j]);
    std::swap(p.pixels[i], p.pixels[j]);
    std::swap(p.is_inlier[i], p.is_inlier[j]);
  }
  return p;
}

}  // namespace trafficloc
