// The augmented training sample keeps image and points consistent: with the pose in the tile
// frame, the tile's points land on the surfaces the (cropped, resized) depth image shows, as
// much with the random crop, rotation and shift as without them.
#include <gtest/gtest.h>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/projection.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/train/training_sample.hpp"
#include "train_fixture.hpp"

namespace trafficloc::train {
namespace {

// Share of the points in the frustum whose depth agrees with the depth image within 1 m.
double surface_agreement(const TrainingSample& s, const DepthMap& depth) {
  std::vector<Eigen::Vector3f> metric;
  for (const Eigen::Vector3f& p : s.tile.points) metric.push_back(p / s.tile_scale);
  const auto projected = project_points(metric, s.K, s.T_cam_tile);
  const auto on = visible_in_depth_map(projected, s.K, depth, 1.0, DepthTest::on_surface);
  std::size_t in = 0, agree = 0;
  for (std::size_t i = 0; i < projected.size(); ++i) {
    in += projected[i].in_frustum;
    agree += on[i];
  }
  return in ? double(agree) / double(in) : 0.0;
}

// The first tile of old_town_02 in the small dataset and its first associated image.
struct FirstTilePair {
  io::IntersectionRecord rec;
  PointCloud map;
  Tile tile;
  int img = 0;
  RgbImage image;
  DepthMap depth;
};

FirstTilePair first_tile_pair() {
  io::Dataset data(test::small_dataset());
  FirstTilePair p;
  p.rec = data.intersection("old_town_02");
  p.map = data.map(p.rec);
  const auto tiles = make_tiles(p.map);
  const io::TileRecord& tr = p.rec.tiles.front();
  const Tile* tile = find_tile(tiles, tr.min_corner);
  TL_CHECK(tile && !tr.images.empty(), "the small dataset's first tile has no image");
  p.tile = *tile;
  p.img = tr.images.front();
  p.image = data.image(p.rec, p.img);
  p.depth = data.depth(p.rec, p.img);
  return p;
}

TEST(TrainingSample, AugmentationKeepsImageAndPointsConsistent) {
  const FirstTilePair pair = first_tile_pair();
  const auto& [rec, map, tile, img, image, depth] = pair;
  const model::ModelConfig cfg = test::tiny_config();
  for (bool augment : {false, true}) {
    SampleOptions so;
    so.augment = augment;
    so.min_crop_scale = 0.6;
    for (std::uint64_t seed : {1, 2, 3}) {
      const TrainingSample s =
          make_training_sample(cfg, image, &depth, rec.images[img].K, rec.images[img].T_cam_world, map, tile, so, seed);
      EXPECT_EQ(s.image.width, cfg.image_width);
      EXPECT_EQ(s.image.height, cfg.image_height);
      // The depth image through the same crop and resize as the image.
      const double aspect = double(cfg.image_width) / cfg.image_height;
      const double scale = s.K.fx / (rec.images[img].K.fx * cfg.image_width / image.width);
      const int cw = int(std::lround(image.width / scale)), ch = int(std::lround(image.width / aspect / scale));
      const DepthMap d = crop_resize(depth, (image.width - cw) / 2, (image.height - ch) / 2, cw, ch, cfg.image_width,
                                     cfg.image_height);
      EXPECT_GT(surface_agreement(s, d), 0.6) << "augment " << augment << " seed " << seed;
      EXPECT_FALSE(s.visible.empty());
    }
  }
}

// Camera effects change the pixels and nothing else of the sample: the same crop, intrinsics,
// points and labels as without them.
TEST(TrainingSample, CameraEffectsChangeOnlyThePixels) {
  const FirstTilePair pair = first_tile_pair();
  const auto& [rec, map, tile, img, image, depth] = pair;
  SampleOptions plain, effects;
  effects.camera_effects = true;
  effects.camera.probability = 1;
  const model::ModelConfig cfg = test::tiny_config();
  const auto& K = rec.images[img].K;
  const auto& T = rec.images[img].T_cam_world;
  const TrainingSample a = make_training_sample(cfg, image, &depth, K, T, map, tile, plain, 4),
                       b = make_training_sample(cfg, image, &depth, K, T, map, tile, effects, 4);
  EXPECT_NE(a.image.rgb, b.image.rgb);
  EXPECT_EQ(a.K.fx, b.K.fx);
  EXPECT_EQ(a.tile.points, b.tile.points);
  EXPECT_EQ(a.in_frustum, b.in_frustum);
  ASSERT_EQ(a.visible.size(), b.visible.size());
}

// GAL labels only for the groups the camera sees (in the frustum and not behind the depth image):
// a group hidden behind a facade must not become the positive of the patch in front of it.
TEST(TrainingSample, GalLabelsOnlyForVisibleGroups) {
  io::Dataset data(test::small_dataset());
  const io::IntersectionRecord rec = data.intersection("old_town_02");
  const PointCloud map = data.map(rec);
  const auto tiles = make_tiles(map);
  const model::ModelConfig cfg = test::tiny_config();
  int hidden_groups = 0, positives = 0;
  for (const io::TileRecord& tr : rec.tiles) {
    const Tile* tile = find_tile(tiles, tr.min_corner);
    if (!tile || tr.images.empty()) continue;
    const int img = tr.images.front();
    const RgbImage image = data.image(rec, img);
    const DepthMap depth = data.depth(rec, img);
    const TrainingSample s = make_training_sample(cfg, image, &depth, rec.images[img].K, rec.images[img].T_cam_world,
                                                  map, *tile, SampleOptions{}, 7);
    const int m = int(s.centres_tile.size());
    ASSERT_EQ(s.gal.centres, m);
    for (int j = 0; j < m; ++j) {
      hidden_groups += !s.in_frustum[j];
      for (int i = 0; i < s.gal.patches; ++i) {
        positives += s.gal.i2p_at(i, j) == kGalPositive;
        if (s.in_frustum[j]) continue;
        EXPECT_NE(s.gal.i2p_at(i, j), kGalPositive) << "hidden group " << j << " is patch " << i << "'s positive";
        EXPECT_EQ(s.gal.p2i_at(j, i), kGalIgnored) << "hidden group " << j << " has a P2I label";
      }
    }
  }
  EXPECT_GT(hidden_groups, 0);
  EXPECT_GT(positives, 0);
}

}  // namespace
}  // namespace trafficloc::train
