#include "localize_fixture.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/sim/dataset_generator.hpp"
#include "trafficloc/train/train_step.hpp"

namespace trafficloc::test {
namespace {

namespace fs = std::filesystem;

constexpr int kSteps = 240;

// The generated intersection, the chosen image and both models, into `dir`.
LocalizeFixture build(const fs::path& dir) {
  LocalizeFixture f;
  f.dataset = (dir / "dataset").string();
  f.intersection = "old_town_02";
  sim::GeneratorSettings s = sim::preset_settings("small", 3);
  sim::GenerateOptions go;
  go.only = {f.intersection};
  sim::generate_dataset(f.dataset, s, go);

  const io::Dataset data(f.dataset);
  const io::IntersectionRecord rec = data.intersection(f.intersection);
  const PointCloud map = data.map(rec);
  // The image that the most tiles see (more tiles, more matches for the
  // multi-tile solve).
  std::vector<double> seen(rec.images.size(), 0);
  for (const io::TileRecord& t : rec.tiles)
    for (std::size_t k = 0; k < t.images.size(); ++k) seen[std::size_t(t.images[k])] += t.fractions[k];
  f.image = int(std::max_element(seen.begin(), seen.end()) - seen.begin());
  const io::ImageRecord& ir = rec.images[std::size_t(f.image)];
  const RgbImage image = data.image(rec, std::size_t(f.image));
  const DepthMap depth = data.depth(rec, std::size_t(f.image));

  const model::ModelConfig cfg = tiny_config();
  cpu::CpuBackend be(1);
  model::TrafficLocNet net(nn::Scope::root(be, 1), cfg);
  f.untrained_model = (dir / "untrained.model").string();
  model::save_model(net, f.untrained_model, false);

  // One sample per tile that sees the image, sampled exactly as localize's
  // prepare_map samples that tile (seed 1 + the tile's index among the map's
  // tiles): the test asks whether the whole path recovers the pose of an image
  // the network has learnt, not whether it generalises.
  const std::vector<Tile> tiles = make_tiles(map);
  std::vector<train::TrainingSample> samples;
  train::SampleOptions so;
  so.augment = false;
  for (const io::TileRecord& tr : rec.tiles) {
    if (std::find(tr.images.begin(), tr.images.end(), f.image) == tr.images.end()) continue;
    const Tile* t = find_tile(tiles, tr.min_corner);
    TL_CHECK(t, "localize fixture: no map tile for a tile record");
    samples.push_back(train::make_training_sample(cfg, image, &depth, ir.K, ir.T_cam_world, map, *t, so,
                                                  1 + std::uint64_t(t - tiles.data())));
  }
  TL_CHECK(!samples.empty(), "localize fixture: no tile sees the chosen image");
  nn::AdamOptions ao;
  ao.lr = 2e-3f;
  nn::Adam adam(net.parameters(), ao);
  std::mt19937_64 rng(11);
  const auto t0 = std::chrono::steady_clock::now();
  for (int step = 0; step < kSteps; ++step) {
    adam.zero_grad();
    const train::StepLosses l = train::train_step(net, samples[std::size_t(step) % samples.size()], {}, rng);
    adam.step();
    if (step % 40 == 0 || step == kSteps - 1)
      std::printf(
          "localize fixture: step %d/%d, %zu tiles, loss %.3f (dta "
          "%.3f, fine_l2 %.3f)\n",
          step, kSteps, samples.size(), l.total(), l.dta, l.fine_l2);
  }
  f.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.trained_model = (dir / "trained.model").string();
  model::save_model(net, f.trained_model, false);
  return f;
}

}  // namespace

const LocalizeFixture& localize_fixture() {
  static const LocalizeFixture fixture = [] {
    // Kept beside the test binary, named after its modification time: a rebuilt
    // binary makes a new fixture (and removes the older ones).
    const fs::path exe = fs::read_symlink("/proc/self/exe");
    const auto stamp = fs::last_write_time(exe).time_since_epoch().count();
    const fs::path root = exe.parent_path();
    const fs::path dir = root / ("localize_fixture_" + std::to_string(stamp));
    const int lock = ::open((root / "localize_fixture.lock").c_str(), O_CREAT | O_RDWR, 0644);
    TL_CHECK(lock >= 0, "localize fixture: cannot open the lock file in " << root.string());
    ::flock(lock, LOCK_EX);
    LocalizeFixture f;
    const fs::path done = dir / "fixture.json";
    try {
      if (!fs::exists(done)) {
        for (const auto& e : fs::directory_iterator(root))
          if (e.path().filename().string().rfind("localize_fixture_", 0) == 0) fs::remove_all(e.path());
        f = build(dir);
        std::ofstream(done) << nlohmann::json{{"dataset", f.dataset},
                                              {"intersection", f.intersection},
                                              {"image", f.image},
                                              {"trained", f.trained_model},
                                              {"untrained", f.untrained_model},
                                              {"train_seconds", f.train_seconds}}
                                   .dump()
                            << "\n";
      } else {
        std::ifstream in(done);
        const nlohmann::json j = nlohmann::json::parse(in);
        f.dataset = j["dataset"];
        f.intersection = j["intersection"];
        f.image = j["image"];
        f.trained_model = j["trained"];
        f.untrained_model = j["untrained"];
        f.train_seconds = j["train_seconds"];
      }
    } catch (...) {
      ::flock(lock, LOCK_UN);
      ::close(lock);
      throw;
    }
    ::flock(lock, LOCK_UN);
    ::close(lock);
    return f;
  }();
  return fixture;
}

}  // namespace trafficloc::test
