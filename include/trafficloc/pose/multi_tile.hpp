#pragma once
// One image matched against several map tiles: solve each tile on its own, then once more on
// the union of every tile's inliers (the paper's final step).
#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "trafficloc/pose/focal_search.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"

namespace trafficloc {

struct TileMatches {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;  // world frame (not the tile's normalised frame)
};

struct MatchRef {
  std::uint32_t tile = 0, match = 0;
  bool operator==(const MatchRef&) const = default;
};

struct MultiTileEstimate {
  std::vector<PoseEstimate> per_tile;  // one per tile, inliers index that tile's matches
  PoseEstimate overall;                // inliers index `overall_matches`
  std::vector<MatchRef> overall_matches;  // the matches of the final solve
  std::vector<MatchRef> overall_inliers;  // overall.inliers mapped back to (tile, match)
};

// When no tile yields a pose, the final solve runs on every match of every tile.
MultiTileEstimate estimate_pose_multi_tile(const std::vector<TileMatches>& tiles,
                                           const Intrinsics& K, const PnpOptions& options = {});

// Unknown focal: the focal is searched on the matches of all tiles together (focal_search.hpp),
// the per-tile and final solves above run with it, and the final pose and focal are refined
// jointly on the union of inliers. width x height: the image the pixels belong to.
MultiTileEstimate estimate_pose_multi_tile_unknown_focal(const std::vector<TileMatches>& tiles,
                                                         int width, int height,
                                                         const FocalSearchOptions& options = {});

}  // namespace trafficloc
