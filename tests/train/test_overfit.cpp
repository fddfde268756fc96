// Overfitting one image-tile pair: every loss falls, coarse matches land in the right patch and
// fine matches near the right pixel. The end-to-end check that the network, the losses and
// their gradients fit together.
#include <gtest/gtest.h>

#include <cstdio>

#include "train_fixture.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/train_step.hpp"

namespace trafficloc::train {
namespace {

TEST(Overfit, OnePairLossesFall) {
  io::Dataset data(test::small_dataset());
  const io::IntersectionRecord rec = data.intersection("old_town_02");
  const PointCloud map = data.map(rec);
  const auto tiles = make_tiles(map);
  // The tile with the most associated images, and its best image.
  const io::TileRecord* best = nullptr;
  for (const auto& t : rec.tiles)
    if (!best || t.images.size() > best->images.size()) best = &t;
  ASSERT_TRUE(best && !best->images.empty());
  const Tile* tile = find_tile(tiles, best->min_corner);
  ASSERT_NE(tile, nullptr);
  const int img = best->images.front();
  const RgbImage image = data.image(rec, img);
  const DepthMap depth = data.depth(rec, img);
  const model::ModelConfig cfg = test::tiny_config();
  SampleOptions so;
  so.augment = false;
  const TrainingSample s = make_training_sample(cfg, image, &depth, rec.images[img].K, rec.images[img].T_cam_world,
                                               map, *tile, so, 5);
  ASSERT_GT(s.visible.size(), 20u);

  cpu::CpuBackend be;
  model::TrafficLocNet net(nn::Scope::root(be, 1), cfg);
  nn::AdamOptions ao;
  ao.lr = 1e-3f;
  nn::Adam adam(net.parameters(), ao);
  LossSwitches sw;
  std::mt19937_64 rng(3);
  StepLosses first, last;
  for (int step = 0; step < 150; ++step) {
    adam.zero_grad();
    last = train_step(net, s, sw, rng);
    if (step == 0) first = last;
    adam.step();
    if (step % 10 == 0)
      std::printf("step %d gal %.4f frustum %.4f coarse %.4f dta %.4f fine_ce %.4f fine_l2 %.4f\n", step, last.gal,
                  last.frustum, last.coarse, last.dta, last.fine_ce, last.fine_l2);
  }
  EXPECT_LT(last.total(), first.total() / 4);
  EXPECT_LT(last.dta, 0.5);      // coarse soft-argmax within half a patch
  EXPECT_LT(last.fine_l2, 1.0);  // fine within one fine cell (4 px at stride 4)
}

}  // namespace
}  // namespace trafficloc::train
