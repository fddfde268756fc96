#include "bench_scene.hpp"

#include <unistd.h>

#include "bench_util.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/sim/dataset_generator.hpp"

namespace trafficloc::cli {

namespace fs = std::filesystem;

BenchScene make_bench_scene(const fs::path& dir, int threads) {
  sim::GeneratorSettings s = sim::preset_settings("small", 1);
  std::vector<sim::IntersectionSpec> kept;
  for (const sim::IntersectionSpec& spec : s.intersections)
    if (spec.role == "train") {
      kept.push_back(spec);
      kept.back().splits = {sim::Split::train};
      break;
    }
  TL_CHECK(!kept.empty(), "bench: the small preset has no train intersection");
  s.intersections = kept;
  s.protocol.train = {1, 6.0, {7.0}, 1, 30.0, {20.0}};
  s.depth = false;
  s.threads = threads > 0 ? threads : 2;
  const double t0 = now_ms();
  sim::generate_dataset(dir.string(), s);
  BenchScene sc;
  sc.generation_s = (now_ms() - t0) / 1000;
  sc.intersection = kept.front().name;
  const io::Dataset ds(dir.string());
  const io::IntersectionRecord rec = ds.intersection(sc.intersection);
  TL_CHECK(!rec.images.empty(), "bench: the generated intersection has no image");
  sc.map = ds.map(rec);
  sc.image = ds.image(rec, 0);
  sc.K = rec.images.front().K;
  return sc;
}

TempFolder::TempFolder(const std::string& name)
    : path(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
  fs::remove_all(path);
}

TempFolder::~TempFolder() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

}  // namespace trafficloc::cli
