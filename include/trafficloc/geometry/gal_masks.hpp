#pragma once
// Target masks of the Geometry-guided Attention Loss (paper Sec. 4.2). For patch i and group
// centre j, with O the camera centre and r_i the ray through patch i's centre pixel:
//   I2P(i, j): angle between r_i and O->P_j; positive below theta_low, negative above
//              theta_up, ignored between.
//   P2I(j, i): distance from P_j to the ray r_i (a half-line from O); positive below d_low,
//              negative above d_up, ignored between.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/patch_grid.hpp"

namespace trafficloc {

enum GalLabel : std::int8_t { kGalIgnored = -1, kGalNegative = 0, kGalPositive = 1 };

struct GalThresholds {
  double theta_low = 10.0 * 3.14159265358979323846 / 180.0;  // rad
  double theta_up = 20.0 * 3.14159265358979323846 / 180.0;   // rad
  double d_low = 3.0;                                          // m
  double d_up = 5.0;                                           // m
};

struct GalMasks {
  int patches = 0, centres = 0;
  std::vector<std::int8_t> i2p;  // patches x centres, row-major
  std::vector<std::int8_t> p2i;  // centres x patches, row-major

  std::int8_t i2p_at(int patch, int centre) const { return i2p[std::size_t(patch) * centres + centre]; }
  std::int8_t p2i_at(int centre, int patch) const { return p2i[std::size_t(centre) * patches + patch]; }
};

// Throws trafficloc::Error for invalid K, an empty grid, thresholds with low > up, or
// non-finite centres.
GalMasks gal_masks(const PatchGrid& grid, const Intrinsics& K, const Pose& T_cam_world,
                   const std::vector<Eigen::Vector3f>& centres_world,
                   const GalThresholds& thresholds = {});

}  // namespace trafficloc
