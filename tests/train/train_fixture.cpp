#include "train_fixture.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/tiling.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/nn/model_file.hpp"

#include "trafficloc/sim/dataset_generator.hpp"

namespace trafficloc::test {

const std::string& small_dataset() {
  static const std::string root = [] {
    const auto dir = std::filesystem::temp_directory_path() / ("trafficloc_train_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    sim::GeneratorSettings s = sim::preset_settings("small", 3);
    sim::GenerateOptions o;
    o.only = {"old_town_02", "old_town_01"};
    sim::generate_dataset(dir.string(), s, o);
    return dir.string();
  }();
  return root;
}

model::ModelConfig tiny_config() {
  model::ModelConfig c;
  c.preset = "tiny";
  c.backbone = "scratch";
  c.image_width = 256;
  c.image_height = 144;
  const int ch[4] = {8, 16, 32, 64};
  for (int i = 0; i < 4; ++i) c.encoder_channels[i] = ch[i];
  c.fine_channels = 16;
  c.points = 2048;
  c.groups = 128;
  c.knn = 8;
  c.point_channels = 32;
  c.local_layers = 1;
  c.dim = 64;
  c.heads = 2;
  c.fusion_blocks = 1;
  return c;
}

train::TrainingSample best_view_sample(const model::ModelConfig& cfg) {
  io::Dataset data(small_dataset());
  const io::IntersectionRecord rec = data.intersection("old_town_02");
  const PointCloud map = data.map(rec);
  const auto tiles = make_tiles(map);
  const io::TileRecord& tr = rec.tiles.front();
  for (const Tile& t : tiles)
    if ((t.min_corner - tr.min_corner).norm() < 1e-3f) {
      const std::size_t best = std::max_element(tr.fractions.begin(), tr.fractions.end()) - tr.fractions.begin();
      const int img = tr.images[best];
      const DepthMap depth = data.depth(rec, img);
      train::SampleOptions so;
      so.augment = false;
      return train::make_training_sample(cfg, data.image(rec, img), &depth, rec.images[img].K,
                                         rec.images[img].T_cam_world, map, t, so, 9);
    }
  throw Error("no tile");
}

double central_difference(nn::Module& net, const std::string& name, std::size_t k, double h,
                          const std::function<double()>& objective) {
  std::vector<nn::TensorRecord> records = nn::snapshot(net);
  const auto w =
      std::find_if(records.begin(), records.end(), [&](const nn::TensorRecord& r) { return r.name == name; });
  TL_CHECK(w != records.end() && k < w->values.size(), "central_difference: no entry " << k << " of " << name);
  const float keep = w->values[k];
  w->values[k] = float(keep + h);
  nn::load_weights(net, records);
  const double up = objective();
  w->values[k] = float(keep - h);
  nn::load_weights(net, records);
  const double down = objective();
  w->values[k] = keep;
  nn::load_weights(net, records);
  return (up - down) / (2 * h);
}

}  // namespace trafficloc::test
