#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/fps.hpp"
#include "trafficloc/geometry/grouping.hpp"
#include "trafficloc/geometry/tile_groups.hpp"

namespace trafficloc {
namespace {

std::vector<Eigen::Vector3f> random_points(std::size_t n, unsigned seed, float scale = 1.f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<Eigen::Vector3f> p(n);
  for (auto& x : p) x = {u(rng), u(rng), 0.3f * u(rng)};
  return p;
}

// Textbook FPS: recompute every point's distance to the whole selected set each step.
std::vector<std::uint32_t> brute_force_fps(const std::vector<Eigen::Vector3f>& p, std::size_t m,
                                           std::uint32_t start) {
  std::vector<std::uint32_t> sel{start};
  while (sel.size() < m) {
    double best = -1;
    std::uint32_t arg = 0;
    for (std::uint32_t i = 0; i < p.size(); ++i) {
      double nearest = std::numeric_limits<double>::infinity();
      for (auto s : sel) nearest = std::min(nearest, double((p[i] - p[s]).squaredNorm()));
      if (nearest > best) best = nearest, arg = i;
    }
    sel.push_back(arg);
  }
  return sel;
}

TEST(Fps, MatchesBruteForceOnSmallClouds) {
  for (unsigned seed = 0; seed < 5; ++seed) {
    const auto pts = random_points(300 + 37 * seed, seed);
    const std::size_t m = 40 + seed;
    EXPECT_EQ(farthest_point_sampling_from(pts, m, seed * 11), brute_force_fps(pts, m, seed * 11))
        << "seed " << seed;
  }
}

TEST(Fps, MatchesPclAndIsSeeded) {
  const auto pts = random_points(5000, 9, 25.f);
  const auto pcl_sel = farthest_point_sampling_pcl(pts, 128, 4);
  EXPECT_EQ(farthest_point_sampling_from(pts, 128, pcl_sel[0]), pcl_sel);
  const auto a = farthest_point_sampling(pts, 64, 1);
  EXPECT_EQ(a, farthest_point_sampling(pts, 64, 1));
  EXPECT_NE(a[0], farthest_point_sampling(pts, 64, 2)[0]);
  // Prefix property: the first k of an FPS of m are the FPS of k.
  const auto longer = farthest_point_sampling_from(pts, 200, a[0]);
  EXPECT_TRUE(std::equal(a.begin(), a.end(), longer.begin()));
}

TEST(Fps, DuplicatesAndBadArguments) {
  std::vector<Eigen::Vector3f> same(10, Eigen::Vector3f(1, 2, 3));
  auto sel = farthest_point_sampling_from(same, 10, 4);
  std::sort(sel.begin(), sel.end());
  EXPECT_EQ(std::unique(sel.begin(), sel.end()), sel.end());  // still distinct indices
  EXPECT_THROW(farthest_point_sampling_from(same, 11, 0), Error);
  EXPECT_THROW(farthest_point_sampling_from(same, 0, 0), Error);
  EXPECT_THROW(farthest_point_sampling_from(same, 3, 10), Error);
  same[2].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(farthest_point_sampling_from(same, 3, 0), Error);
}

TEST(Fps, TwentyThousandToTwelveHundredMatchesPcl) {
  // The network's sizes (a 20480-point tile to 1280 centres); its time is reported by
  // `trafficloc bench pose` (FPS table), not asserted here.
  const auto pts = random_points(20480, 3, 25.f);
  const auto pcl_sel = farthest_point_sampling_pcl(pts, 1280, 5);
  const auto sel = farthest_point_sampling_from(pts, 1280, pcl_sel[0]);
  ASSERT_EQ(sel.size(), 1280u);
  EXPECT_EQ(sel, pcl_sel);
  auto sorted = sel;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end());
}

TEST(Grouping, EveryPointJoinsItsNearestCentreExactlyOnce) {
  const auto pts = random_points(4000, 5, 10.f);
  const auto centres_idx = farthest_point_sampling(pts, 97, 1);
  const auto centres = gather_points(pts, centres_idx);
  const PointGroups g = group_by_nearest_centre(pts, centres);
  ASSERT_EQ(g.group_of_point.size(), pts.size());
  ASSERT_EQ(g.members.size(), centres.size());
  std::vector<int> seen(pts.size(), 0);
  for (std::size_t c = 0; c < g.members.size(); ++c)
    for (auto i : g.members[c]) {
      ++seen[i];
      EXPECT_EQ(g.group_of_point[i], c);
    }
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    float best = std::numeric_limits<float>::infinity();
    for (const auto& c : centres) best = std::min(best, (pts[i] - c).squaredNorm());
    EXPECT_FLOAT_EQ((pts[i] - centres[g.group_of_point[i]]).squaredNorm(), best) << i;
  }
  // A centre is its own nearest centre.
  for (std::size_t c = 0; c < centres_idx.size(); ++c)
    EXPECT_EQ(g.group_of_point[centres_idx[c]], c);
}

TEST(Grouping, KnnOfCentresMatchesBruteForce) {
  const auto centres = random_points(200, 6, 5.f);
  const std::size_t k = 16;
  const auto knn = knn_of_centres(centres, k);
  ASSERT_EQ(knn.size(), centres.size() * k);
  for (std::size_t c = 0; c < centres.size(); ++c) {
    std::vector<std::pair<float, std::uint32_t>> d;
    for (std::uint32_t j = 0; j < centres.size(); ++j)
      d.push_back({(centres[c] - centres[j]).squaredNorm(), j});
    std::sort(d.begin(), d.end());
    EXPECT_EQ(knn[c * k], c);
    for (std::size_t j = 0; j < k; ++j)
      EXPECT_FLOAT_EQ((centres[c] - centres[knn[c * k + j]]).squaredNorm(), d[j].first);
  }
  EXPECT_THROW(knn_of_centres(centres, 201), Error);
  EXPECT_THROW(knn_of_centres(centres, 0), Error);
  EXPECT_THROW(group_by_nearest_centre(centres, {}), Error);
}

TEST(TileGroups, OneCallMatchesThePieces) {
  const auto pts = random_points(20480, 8, 1.f);
  const TileGroups g = make_tile_groups(pts, 512, 16, 77);
  EXPECT_EQ(g.centre_indices, farthest_point_sampling(pts, 512, 77));
  ASSERT_EQ(g.centres.size(), 512u);
  EXPECT_EQ(g.centres[5], pts[g.centre_indices[5]]);
  EXPECT_EQ(g.groups.group_of_point.size(), pts.size());
  std::size_t members = 0;
  for (const auto& m : g.groups.members) members += m.size();
  EXPECT_EQ(members, pts.size());
  EXPECT_EQ(g.centre_knn, knn_of_centres(g.centres, 16));
  EXPECT_THROW(make_tile_groups(pts, 10, 16, 1), Error);  // k > M
}

}  // namespace
}  // namespace trafficloc
