// `trafficloc bench model`: the network's forward per image-tile pair by stage, a training
// step, GFLOP per forward next to the GEMM rate of the same run, on each preset and backend.
#include <Eigen/Geometry>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "args.hpp"
#include "backend_choice.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "trafficloc/core/gemm.hpp"
#include "trafficloc/geometry/tiling.hpp"
#include "trafficloc/model/trafficloc_net.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/train_step.hpp"

namespace trafficloc::cli {
namespace {

using namespace tensor;

// A synthetic scene: ground, walls and poles in a 50 m tile, a camera 7 m up looking into it.
struct BenchScene {
  PointCloud map;
  Tile tile;
  RgbImage image;
  Intrinsics K;
  Pose T_cam_world;
};

BenchScene bench_scene(const model::ModelConfig& c) {
  BenchScene s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 50.f), h(0.f, 8.f);
  for (int i = 0; i < 60000; ++i) {
    const float x = u(rng), y = u(rng);
    const int kind = i % 4;
    if (kind < 2) s.map.xyz.push_back({x, y, 0.f});
    else if (kind == 2) s.map.xyz.push_back({std::floor(x / 10.f) * 10.f, y, h(rng)});
    else s.map.xyz.push_back({x, std::floor(y / 12.f) * 12.f, h(rng)});
  }
  s.tile = make_tiles(s.map).front();
  s.image = RgbImage(c.image_width, c.image_height);
  for (auto& v : s.image.rgb) v = std::uint8_t(rng() & 255);
  s.K = Intrinsics::from_hfov(c.image_width, c.image_height, M_PI / 2);
  // Camera at (5, 5, 7) looking along +x+y, pitched down 25 degrees.
  const Eigen::Vector3d centre(5, 5, 7), fwd = Eigen::Vector3d(std::cos(0.44), std::cos(0.44), -std::sin(0.44) * 1.41).normalized();
  const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized(), down = fwd.cross(right);
  s.T_cam_world.R.row(0) = right.transpose();
  s.T_cam_world.R.row(1) = down.transpose();
  s.T_cam_world.R.row(2) = fwd.transpose();
  s.T_cam_world.t = -s.T_cam_world.R * centre;
  return s;
}

struct Timing {
  double image_ms = 0, tile_ms = 0, fine_ms = 0, train_ms = 0;
};

Timing time_model(Backend& be, const model::ModelConfig& c, int runs) {
  const BenchScene sc = bench_scene(c);
  model::TrafficLocNet net(nn::Scope::root(be, 1), c);
  train::SampleOptions so;
  so.augment = false;
  const train::TrainingSample sample =
      train::make_training_sample(c, sc.image, nullptr, sc.K, sc.T_cam_world, sc.map, sc.tile, so, 3);
  nn::Adam adam(net.parameters(), {});
  std::vector<double> img, tile, fine, step;
  Arena arena(be);
  for (int r = 0; r < runs + 1; ++r) {  // the first run warms up (kernels, arena)
    {
      NoGradGuard ng;
      double t0 = now_ms();
      const model::EncodedImage e = net.encode_image(model::image_tensor(be, sample.image));
      be.finish();
      double t1 = now_ms();
      const model::TileOutput o = net.match_tile(e, sample.tile, false);
      o.similarity.to_host();
      double t2 = now_ms();
      const int64_t m = o.similarity.dim(0);
      std::vector<int32_t> rows(static_cast<std::size_t>(m));
      std::vector<Eigen::Vector2i> tl(static_cast<std::size_t>(m), Eigen::Vector2i(0, 0));
      for (int64_t i = 0; i < m; ++i) rows[std::size_t(i)] = int32_t(i);
      const Tensor uv = window_soft_argmax(reshape(o.similarity, {m, c.grid_rows(), c.grid_cols()}), 2, c.coarse_temperature);
      soft_argmax(net.fine_logits(e, o, rows, tl), 1.f).to_host();
      uv.to_host();
      double t3 = now_ms();
      if (r > 0) img.push_back(t1 - t0), tile.push_back(t2 - t1), fine.push_back(t3 - t2);
    }
    std::mt19937_64 rng(r);
    double t0 = now_ms();
    adam.zero_grad();
    train::train_step(net, sample, {}, rng);
    adam.step();
    be.finish();
    if (r > 0) step.push_back(now_ms() - t0);
  }
  return {median(img), median(tile), median(fine), median(step)};
}

double gemm_gflops(Backend& be) {
  const int n = 512;
  Tensor a = Tensor::full(be, {n, n}, 0.5), b = Tensor::full(be, {n, n}, 0.25);
  NoGradGuard ng;
  matmul(a, b).to_host();
  std::vector<double> t;
  for (int r = 0; r < 5; ++r) {
    const double t0 = now_ms();
    matmul(a, b).to_host();
    t.push_back(now_ms() - t0);
  }
  return 2.0 * n * n * n / (median(t) * 1e6);
}

int run_bench_model(const Args& args) {
  ArgParser p("trafficloc bench model [--presets edge,paper] [--backends cpu,vulkan] [--runs N] [--json]\n"
              "Times the network per image-tile pair by stage (image encoder once per image, the tile's point\n"
              "encoder + fusion + heads, fine matching of every group) and one training step.",
              {{"presets", "comma-separated model presets", true, "edge"},
               {"backends", "comma-separated backends (cpu, vulkan)", true, "cpu,vulkan"},
               {"device", "Vulkan device index or name substring", true, ""},
               threads_option(),
               integer_option("runs", "timed runs (median reported)", "3", 1),
               flag_option("json", "print JSON instead of a table")});
  if (!p.parse(args)) return 0;
  const int runs = p.get_int("runs");
  const auto backends = choice_list_value(p.get("backends"), "backends", {"cpu", "vulkan"});
  const auto presets = choice_list_value(p.get("presets"), "presets", {"edge", "paper"});
  nlohmann::json out = nlohmann::json::array();
  if (!p.has("json"))
    std::cout << "| preset | backend | image encoder ms | tile (points + fusion + heads) ms | fine ms | forward ms "
                 "| train step ms | samples/s | GEMM 512^3 GFLOP/s |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& backend_name : backends) {
    auto be = make_backend(backend_name, p.get("device"), p.get_int("threads"));
    const double gf = gemm_gflops(*be);
    for (const std::string& preset : presets) {
      const model::ModelConfig c = model::model_preset(preset);
      const Timing t = time_model(*be, c, runs);
      const double fwd = t.image_ms + t.tile_ms + t.fine_ms;
      if (p.has("json"))
        out.push_back({{"preset", preset}, {"backend", backend_name}, {"device", be->name()},
                       {"image_encoder_ms", t.image_ms}, {"tile_ms", t.tile_ms}, {"fine_ms", t.fine_ms},
                       {"forward_ms", fwd}, {"train_step_ms", t.train_ms}, {"samples_per_s", 1000.0 / t.train_ms},
                       {"gemm_gflops", gf}});
      else
        std::cout << format("| %s | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | %.1f |\n", preset.c_str(),
                            backend_name.c_str(), t.image_ms, t.tile_ms, t.fine_ms, fwd, t.train_ms, 1000.0 / t.train_ms, gf);
    }
  }
  if (p.has("json")) std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(bench_model, "bench model", "the network's forward by stage and a training step, per preset and backend", run_bench_model);

}  // namespace trafficloc::cli
