#include "trafficloc/localize/pose_score.hpp"

#include <algorithm>
#include <cmath>

#include "trafficloc/core/error.hpp"

namespace trafficloc::localize {

PoseScore score_pose(const std::vector<TileEvidence>& tiles, const Pose& T, const Intrinsics& K, const PatchGrid& grid,
                     const PoseScoreOptions& o, int inliers) {
  PoseScore s;
  s.inliers = inliers;
  const int n = o.neighbourhood;
  double mass_in = 0, mass_total = 0;
  for (const TileEvidence& t : tiles) {
    TL_CHECK(t.in_frustum.size() == t.centres.size() &&
                 t.patch_probability.size() == t.centres.size() * std::size_t(grid.count()),
             "score_pose: the evidence of a tile does not match its groups and the patch grid");
    for (std::size_t g = 0; g < t.centres.size(); ++g) {
      const Eigen::Vector3d x = T * t.centres[g];
      bool in_image = false;
      Eigen::Vector2i patch;
      if (x.z() > o.min_depth) {
        const Eigen::Vector2d px(K.fx * x.x() / x.z() + K.cx, K.fy * x.y() / x.z() + K.cy);
        patch = grid.patch_of(px);
        in_image = grid.contains(patch);
      }
      // Clamped so that one confident group cannot outweigh all others.
      const double p = std::clamp(double(t.in_frustum[g]), 0.02, 0.98);
      mass_total += t.in_frustum[g];
      if (!in_image) {
        s.frustum += std::log(1 - p);
        continue;
      }
      mass_in += t.in_frustum[g];
      ++s.groups_in_image;
      const float* row = &t.patch_probability[g * std::size_t(grid.count())];
      double mass = 0;
      for (int r = std::max(0, patch.y() - n); r <= std::min(grid.rows - 1, patch.y() + n); ++r)
        for (int c = std::max(0, patch.x() - n); c <= std::min(grid.cols - 1, patch.x() + n); ++c)
          mass += row[grid.index(c, r)];
      s.similarity += mass;
      s.weighted_similarity += t.in_frustum[g] * mass;
    }
  }
  s.coverage = mass_total > 0 ? mass_in / mass_total : 0;
  s.total = s.similarity / std::max(1, s.groups_in_image) * inliers + o.frustum_weight * s.frustum;
  return s;
}

}  // namespace trafficloc::localize
