#pragma once
// Target masks of the Geometry-guided Attention Loss (paper Sec. 4.2). For patch i and group
// centre j, with O the camera centre and r_i the ray through patch i's centre pixel:
//   I2P(i, j): angle between r_i and O->P_j; positive below theta_low, negative above
//              theta_up, ignored between.
//   P2I(j, i): distance from P_j to the ray r_i (a half-line from O); positive below d_low,
//              negative above d_up, ignored between.
// Only groups the camera sees carry labels (the authors' code): a group hidden behind a facade or
// outside the image has no patch to attend to, so its P2I row is ignored and it is never an I2P
// positive (it stays an I2P negative where its angle says so). A patch with fewer than
// min_i2p_positives positives keeps no I2P negatives either (sky, ground without groups): the
// authors drop patches with 10 or fewer positives of 512 nodes; 5 of 256 groups is the same share.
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
  int min_i2p_positives = 5;
};

struct GalMasks {
  int patches = 0, centres = 0;
  std::vector<std::int8_t> i2p;  // patches x centres, row-major
  std::vector<std::int8_t> p2i;  // centres x patches, row-major

  std::int8_t i2p_at(int patch, int centre) const { return i2p[std::size_t(patch) * centres + centre]; }
  std::int8_t p2i_at(int centre, int patch) const { return p2i[std::size_t(centre) * patches + patch]; }
};

// visible: one flag per centre (non-zero: the camera sees it). Throws trafficloc::Error for
// invalid K, an empty grid, thresholds with low > up, a visibility list of the wrong size or
// non-finite centres.
GalMasks gal_masks(const PatchGrid& grid, const Intrinsics& K, const Pose& T_cam_world,
                   const std::vector<Eigen::Vector3f>& centres_world, const std::vector<std::int8_t>& visible,
                   const GalThresholds& thresholds = {});

}  // namespace trafficloc
