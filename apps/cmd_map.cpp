// `trafficloc map prepare` and `trafficloc map info`: the tiles a camera can see, sampled and
// grouped for the network once, in one file an edge box localizes from (localize --map).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "args.hpp"
#include "command.hpp"
#include "localize_options.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/geometry/point_cloud_io.hpp"
#include "trafficloc/localize/map_file.hpp"
#include "trafficloc/model/model_loading.hpp"

namespace trafficloc::cli {
namespace {

double mib(std::uintmax_t bytes) { return double(bytes) / (1 << 20); }

int run_map_prepare(const Args& args) {
  ArgParser p("trafficloc map prepare --map MAP.pcd|.ply --out SITE.tlmap [--prior x,y[,radius]] [--model FILE]\n"
              "Cuts the map into the network's tiles, samples and groups each one as the model needs, and writes\n"
              "them (with the ground heights the camera prior uses) to one checksummed file that\n"
              "`trafficloc localize --map SITE.tlmap` reads in place of the point cloud. With --prior only the\n"
              "tiles near the camera are kept.",
              {{"map", "point cloud map (.pcd or .ply, metres, z up)", true, ""},
               {"out", "prepared map file to write", true, ""},
               prior_option(),
               {"model", "the model the tiles are prepared for (default: the shipped model)", true, ""},
               flag_option("force", "overwrite --out")});
  if (!p.parse(args)) return 0;
  if (p.get("map").empty() || p.get("out").empty()) throw UsageError("--map and --out are required");
  localize::MapOptions options;
  read_prior_option(p, options);
  check_output_file(p.get("out"), "out", p.has("force"));
  const auto start = std::chrono::steady_clock::now();
  const PointCloud map = read_point_cloud(p.get("map"));
  cpu::CpuBackend cpu(1);
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");
  const auto net = model::load_model(cpu, model_path);
  const localize::PreparedMap prepared = localize::prepare_map(net->config, map, options);
  localize::write_prepared_map(p.get("out"), prepared, net->config, options, p.get("map"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s: %zu tiles of %d points (%d groups), %.1f MiB from a %zu-point map (%.1f MiB), %.1f s\n",
              p.get("out").c_str(), prepared.tiles.size(), net->config.points, net->config.groups,
              mib(std::filesystem::file_size(p.get("out"))), map.size(), mib(std::filesystem::file_size(p.get("map"))),
              seconds);
  return 0;
}

int run_map_info(const Args& args) {
  ArgParser p("trafficloc map info SITE.tlmap [--model FILE]\n"
              "Prints what a prepared map holds (tiles, the network input they were prepared for, the prior and\n"
              "the source map) after checking it against the model (default: the shipped model).",
              {{"model", "model file to check the map against", true, ""}}, {1, 1, "one prepared map file"});
  if (!p.parse(args)) return 0;
  cpu::CpuBackend cpu(1);
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");
  const auto net = model::load_model(cpu, model_path);
  localize::PreparedMapInfo info;
  const localize::PreparedMap map = localize::read_prepared_map(p.positional()[0], net->config, &info);
  std::printf("tiles   %zu of %.0f m (stride %.0f m, at least %zu points)\n", info.tiles, info.options.tiling.size,
              info.options.tiling.stride, info.options.tiling.min_points);
  std::printf("input   %d points, %d groups, k %d per tile (seed %llu)\n", info.points, info.groups, info.knn,
              (unsigned long long)info.options.seed);
  if (info.options.prior)
    std::printf("prior   within %.0f m of (%.1f, %.1f)\n", info.options.prior_radius, info.options.prior->x(),
                info.options.prior->y());
  else
    std::printf("prior   none (every tile of the map)\n");
  std::printf("ground  %d x %d cells of %.1f m\nsource  %s\n", map.ground.cols(), map.ground.rows(), map.ground.cell(),
              info.source.c_str());
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(map_prepare, "map prepare", "the tiles of a map ready for the network, in one file for an edge box",
                   run_map_prepare);
TRAFFICLOC_COMMAND(map_info, "map info", "what a prepared map file holds", run_map_info);

}  // namespace trafficloc::cli
