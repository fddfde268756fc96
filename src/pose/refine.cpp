#include "trafficloc/pose/refine.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "trafficloc/core/error.hpp"

namespace trafficloc {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

struct Problem {
  const std::vector<Eigen::Vector2d>& pixels;
  const std::vector<Eigen::Vector3d>& points;
  const std::vector<std::uint32_t>& subset;
  double cx, cy, fx0, fy0;

  // Sum of squared residuals; points behind the camera cost a large constant.
  double cost(const Pose& T, double scale) const {
    double c = 0;
    for (auto i : subset) {
      const Eigen::Vector3d x = T * points[i];
      if (x.z() <= 1e-9) {
        c += 1e12;
        continue;
      }
      const double du = scale * fx0 * x.x() / x.z() + cx - pixels[i].x();
      const double dv = scale * fy0 * x.y() / x.z() + cy - pixels[i].y();
      c += du * du + dv * dv;
    }
    return c;
  }
};

}  // namespace

RefineResult refine_pose_lm(const std::vector<Eigen::Vector2d>& pixels,
                            const std::vector<Eigen::Vector3d>& points,
                            const std::vector<std::uint32_t>& subset, const Intrinsics& K,
                            const Pose& T_cam_world, const RefineOptions& options) {
  const std::size_t min_matches = options.refine_focal ? 5 : 4;
  TL_CHECK(subset.size() >= min_matches,
           "refine_pose_lm: " << subset.size() << " matches; need at least " << min_matches);
  TL_CHECK(pixels.size() == points.size(), "refine_pose_lm: size mismatch");
  for (auto i : subset) TL_CHECK(i < points.size(), "refine_pose_lm: index " << i << " out of range");
  TL_CHECK(K.valid(), "refine_pose_lm: invalid intrinsics");

  const Problem prob{pixels, points, subset, K.cx, K.cy, K.fx, K.fy};
  const int np = options.refine_focal ? 7 : 6;  // rotation (3), translation (3), log focal
  Pose T = T_cam_world;
  double log_scale = 0;
  double cost = prob.cost(T, 1.0);
  RefineResult result;
  result.initial_rms = std::sqrt(cost / double(subset.size()));
  double lambda = 1e-3;
  int it = 0;
  bool converged = false;
  while (!converged && it < options.max_iterations) {
    ++it;
    const double scale = std::exp(log_scale);
    const double fx = scale * K.fx, fy = scale * K.fy;
    Eigen::Matrix<double, 7, 7> H = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> g = Eigen::Matrix<double, 7, 1>::Zero();
    for (auto i : subset) {
      const Eigen::Vector3d x = T * points[i];
      if (x.z() <= 1e-9) continue;
      const double iz = 1.0 / x.z();
      const Eigen::Vector2d r(fx * x.x() * iz + K.cx - pixels[i].x(),
                              fy * x.y() * iz + K.cy - pixels[i].y());
      Eigen::Matrix<double, 2, 3> d_proj;  // d(u, v) / d x_cam
      d_proj << fx * iz, 0, -fx * x.x() * iz * iz, 0, fy * iz, -fy * x.y() * iz * iz;
      Eigen::Matrix<double, 2, 7> J = Eigen::Matrix<double, 2, 7>::Zero();
      // Left perturbation T <- (exp(w) R, exp(w) t + dt)... linearised: dx = -[x]_x w + dt.
      J.block<2, 3>(0, 0) = -d_proj * skew(x);
      J.block<2, 3>(0, 3) = d_proj;
      J(0, 6) = fx * x.x() * iz;  // d u / d log scale
      J(1, 6) = fy * x.y() * iz;
      H += J.transpose() * J;
      g += J.transpose() * r;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::MatrixXd A = H.topLeftCorner(np, np);
      A.diagonal() += lambda * (A.diagonal().array() + 1e-9).matrix();
      const Eigen::VectorXd delta = A.ldlt().solve(-g.head(np));
      if (!delta.allFinite()) {
        lambda *= 10;
        continue;
      }
      const Eigen::Matrix3d dR = exp_so3(delta.head<3>());
      Pose candidate{dR * T.R, dR * T.t + delta.segment<3>(3)};
      const double candidate_log_scale = log_scale + (options.refine_focal ? delta[6] : 0.0);
      const double c = prob.cost(candidate, std::exp(candidate_log_scale));
      // The step's size: rotation and log focal in radians, translation relative to |t|.
      const double step = std::max({delta.head<3>().norm(),
                                    delta.segment<3>(3).norm() / (1.0 + T.t.norm()),
                                    options.refine_focal ? std::abs(delta[6]) : 0.0});
      if (c < cost) {
        const double rel = (cost - c) / std::max(cost, 1e-300);
        T = candidate;
        log_scale = candidate_log_scale;
        cost = c;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (rel < options.relative_cost_tolerance || step < options.step_tolerance) converged = true;
      } else if (step < options.step_tolerance) {
        improved = true;  // the minimum to the precision of the steps: nothing left to gain
        converged = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) converged = true;  // no damping lowers the cost: at the minimum
  }
  result.T_cam_world = T;
  result.K = K;
  result.K.fx = K.fx * std::exp(log_scale);
  result.K.fy = K.fy * std::exp(log_scale);
  result.final_rms = std::sqrt(cost / double(subset.size()));
  result.iterations = it;
  result.converged = converged;
  return result;
}

}  // namespace trafficloc
