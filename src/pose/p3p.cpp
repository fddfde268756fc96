#include "trafficloc/pose/p3p.hpp"

#include <algorithm>
#include <cmath>

namespace trafficloc {
namespace {

// The largest real root of x^3 + a x^2 + b x + c (closed form, then Newton polish).
double largest_cubic_root(double a, double b, double c) {
  const double p = b - a * a / 3.0;
  const double q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
  const double disc = 0.25 * q * q + p * p * p / 27.0;
  double x;
  if (disc > 0) {
    const double sq = std::sqrt(disc);
    x = std::cbrt(-0.5 * q + sq) + std::cbrt(-0.5 * q - sq) - a / 3.0;
  } else {
    const double r = std::sqrt(std::max(-p / 3.0, 0.0));
    const double arg = r > 0 ? std::clamp(-0.5 * q / (r * r * r), -1.0, 1.0) : 0.0;
    x = 2.0 * r * std::cos(std::acos(arg) / 3.0) - a / 3.0;
  }
  for (int it = 0; it < 2; ++it) {
    const double f = ((x + a) * x + b) * x + c;
    const double df = (3.0 * x + 2.0 * a) * x + b;
    if (df == 0) break;
    x -= f / df;
  }
  return x;
}

// Real roots of c4 v^4 + c3 v^3 + c2 v^2 + c1 v + c0 by Ferrari's method (depressed quartic,
// resolvent cubic, two quadratics), each polished with Newton steps on the quartic.
int quartic_real_roots(double c4, double c3, double c2, double c1, double c0, double roots[4]) {
  if (!(std::abs(c4) > 1e-14 * (std::abs(c3) + std::abs(c2) + std::abs(c1) + std::abs(c0))))
    return 0;  // (nearly) not a quartic: a degenerate configuration
  const double a = c3 / c4, b = c2 / c4, c = c1 / c4, d = c0 / c4;
  // v = y - a/4: y^4 + p y^2 + q y + r = 0.
  const double aa = a * a;
  const double p = b - 3.0 * aa / 8.0;
  const double q = c - a * b / 2.0 + aa * a / 8.0;
  const double r = d - a * c / 4.0 + aa * b / 16.0 - 3.0 * aa * aa / 256.0;
  double y[4];
  int n = 0;
  auto quadratic = [&](double B, double C) {  // y^2 + B y + C = 0
    const double disc = B * B - 4.0 * C;
    if (disc < 0) return;
    const double sq = std::sqrt(disc);
    y[n++] = 0.5 * (-B + sq);
    y[n++] = 0.5 * (-B - sq);
  };
  // (y^2 + p/2 + m)^2 = 2m (y - q / 4m)^2 for the resolvent root m > 0.
  const double m = largest_cubic_root(p, 0.25 * p * p - r, -0.125 * q * q);
  if (m > 1e-12 * (1.0 + std::abs(p))) {
    const double s = std::sqrt(2.0 * m);
    const double k = q / (2.0 * s);
    quadratic(-s, 0.5 * p + m + k);
    quadratic(s, 0.5 * p + m - k);
  } else {  // q = 0: biquadratic in y^2
    const double disc = p * p - 4.0 * r;
    if (disc >= 0) {
      for (double z : {0.5 * (-p + std::sqrt(disc)), 0.5 * (-p - std::sqrt(disc))}) {
        if (z < 0) continue;
        y[n++] = std::sqrt(z);
        y[n++] = -std::sqrt(z);
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    double v = y[i] - a / 4.0;
    for (int it = 0; it < 2; ++it) {
      const double f = (((v + a) * v + b) * v + c) * v + d;
      const double df = ((4.0 * v + 3.0 * a) * v + 2.0 * b) * v + c;
      if (df == 0) break;
      v -= f / df;
    }
    roots[i] = v;
  }
  return n;
}

// Orthonormal frame of a triangle: x along p1->p2, z normal to the triangle.
Eigen::Matrix3d triangle_frame(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                               const Eigen::Vector3d& p3) {
  const Eigen::Vector3d e1 = (p2 - p1).normalized();
  const Eigen::Vector3d e3 = e1.cross(p3 - p1).normalized();
  Eigen::Matrix3d F;
  F.col(0) = e1;
  F.col(1) = e3.cross(e1);
  F.col(2) = e3;
  return F;
}

}  // namespace

int solve_p3p(const Eigen::Vector3d bearings[3], const Eigen::Vector3d points[3],
              std::vector<Pose>& solutions) {
  Eigen::Vector3d j[3];
  for (int k = 0; k < 3; ++k) {
    const double n = bearings[k].norm();
    if (!(n > 0)) return 0;
    j[k] = bearings[k] / n;
  }
  // Sides opposite each point and cosines of the angles between the rays.
  const double a2 = (points[1] - points[2]).squaredNorm();
  const double b2 = (points[0] - points[2]).squaredNorm();
  const double c2 = (points[0] - points[1]).squaredNorm();
  if (!(a2 > 0 && b2 > 0 && c2 > 0)) return 0;
  const double ca = j[1].dot(j[2]), cb = j[0].dot(j[2]), cg = j[0].dot(j[1]);
  const double q1 = (a2 - c2) / b2, q2 = (a2 + c2) / b2, q3 = (b2 - c2) / b2,
               q4 = (b2 - a2) / b2;
  const double caca = ca * ca, cbcb = cb * cb, cgcg = cg * cg;
  // Grunert's quartic in v = s3 / s1.
  const double A4 = (q1 - 1) * (q1 - 1) - 4 * c2 / b2 * caca;
  const double A3 = 4 * (q1 * (1 - q1) * cb - (1 - q2) * ca * cg + 2 * c2 / b2 * caca * cb);
  const double A2 = 2 * (q1 * q1 - 1 + 2 * q1 * q1 * cbcb + 2 * q3 * caca - 4 * q2 * ca * cb * cg +
                         2 * q4 * cgcg);
  const double A1 = 4 * (-q1 * (1 + q1) * cb + 2 * a2 / b2 * cgcg * cb - (1 - q2) * ca * cg);
  const double A0 = (1 + q1) * (1 + q1) - 4 * a2 / b2 * cgcg;
  double roots[4];
  const int nroots = quartic_real_roots(A4, A3, A2, A1, A0, roots);

  const Eigen::Matrix3d F_world = triangle_frame(points[0], points[1], points[2]);
  if (!F_world.allFinite()) return 0;  // collinear world points
  int added = 0;
  for (int r = 0; r < nroots; ++r) {
    const double v = roots[r];
    const double den = 2 * (cg - v * ca);
    if (std::abs(den) < 1e-12) continue;
    const double u = ((-1 + q1) * v * v - 2 * q1 * cb * v + 1 + q1) / den;
    const double s1_sq_den = 1 + v * v - 2 * v * cb;
    if (!(s1_sq_den > 0) || !(u > 0) || !(v > 0)) continue;
    const double s1 = std::sqrt(b2 / s1_sq_den);
    const Eigen::Vector3d p1 = s1 * j[0], p2 = u * s1 * j[1], p3 = v * s1 * j[2];
    // Reject spurious roots: the triangle must have the world triangle's sides.
    const double tol = 1e-6 * (a2 + b2 + c2);
    if (std::abs((p2 - p3).squaredNorm() - a2) > tol ||
        std::abs((p1 - p2).squaredNorm() - c2) > tol)
      continue;
    const Eigen::Matrix3d F_cam = triangle_frame(p1, p2, p3);
    Pose T;
    T.R = F_cam * F_world.transpose();
    T.t = p1 - T.R * points[0];
    if (!T.R.allFinite() || !T.t.allFinite()) continue;
    solutions.push_back(T);
    ++added;
  }
  return added;
}

}  // namespace trafficloc
