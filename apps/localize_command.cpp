#include "localize_command.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "backend_choice.hpp"
#include "localize_options.hpp"
#include "localize_report.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/localize/map_file.hpp"
#include "trafficloc/localize/overlay.hpp"
#include "trafficloc/model/model_loading.hpp"

namespace trafficloc::cli {

namespace fs = std::filesystem;

int run_localize_command(const std::vector<std::string>& args, const LocalizeCommand& command) {
  const bool clouds = bool(command.read_point_cloud);
  ArgParser p(
      command.program + " --map " + (clouds ? "MAP.pcd|.ply|.tlmap" : "SITE.tlmap") +
          " --image CAM.png [--intrinsics fx,fy,cx,cy | --hfov DEG] [options]\n"
          "Localizes one camera image in a LiDAR map: prints the pose (T_cam_world, position, yaw/pitch/roll),\n"
          "the focal, inliers, reprojection error, time per stage and a verdict (ok / uncertain / failed).\n"
          "Without --intrinsics or --hfov the focal is estimated.",
      with_options({{"map",
                     clouds ? "point cloud map (.pcd or .ply, metres, z up), or a prepared map (trafficloc map prepare)"
                            : "prepared map (trafficloc map prepare)",
                     true, ""},
                    {"image", "camera image (PNG or JPEG, any size)", true, ""},
                    {"intrinsics", "fx,fy,cx,cy in pixels of the image", true, ""},
                    number_option("hfov", "horizontal field of view in degrees (centred principal point)", "", 1, 179),
                    prior_option(),
                    {"model", "model file (default: the shipped models/trafficloc_edge.model)", true, ""},
                    choice_option("backend", "cpu or vulkan", "cpu", {"cpu", "vulkan"}),
                    device_option(),
                    device_profile_option(),
                    precision_option(),
                    threads_option(),
                    {"json", "write the result as JSON to this file", true, ""},
                    {"overlay", "write a picture (map projected with the pose, matches) to this PNG", true, ""},
                    flag_option("force", "overwrite existing --json / --overlay files")},
                   localize_option_specs()));
  if (!p.parse(args)) return 0;
  if (p.get("map").empty() || p.get("image").empty()) throw UsageError("--map and --image are required");
  const localize::LocalizeOptions lo = localize_options_from(p);  // its usage errors before any file is read
  if (p.has("intrinsics") && p.has("hfov")) throw UsageError("give --intrinsics or --hfov, not both");
  for (const char* out : {"json", "overlay"}) check_output_file(p.get(out), out, p.has("force"));
  if (!p.get("json").empty() && p.get("json") == p.get("overlay")) throw UsageError("--json and --overlay name the same file");
  localize::MapOptions mo;
  read_prior_option(p, mo);
  std::vector<double> intrinsics;
  if (p.has("intrinsics")) {
    intrinsics = number_list_value(p.get("intrinsics"), "intrinsics");
    if (intrinsics.size() != 4) throw UsageError("--intrinsics expects fx,fy,cx,cy, got '" + p.get("intrinsics") + "'");
  }

  StagedOutputs outputs;  // both files or neither, their folders checked before the work
  const std::string json_tmp = p.get("json").empty() ? "" : outputs.staged(p.get("json"));
  const std::string overlay_tmp = p.get("overlay").empty() ? "" : outputs.staged(p.get("overlay"));
  const RgbImage image = read_png(p.get("image"));  // any format OpenCV decodes (PNG, JPEG)
  std::optional<Intrinsics> K;
  if (!intrinsics.empty()) {
    K = Intrinsics{intrinsics[0], intrinsics[1], intrinsics[2], intrinsics[3], image.width, image.height};
  } else if (p.has("hfov")) {
    const double deg = p.get_double("hfov");
    K = Intrinsics::from_hfov(image.width, image.height, deg * M_PI / 180);
  }
  if (K) localize::check_intrinsics(*K, image.width, image.height);  // before the slow steps
  auto backend = make_backend(p.get("backend"), vulkan_options(p), p.get_int("threads"));
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");
  const auto net = model::load_model(*backend, model_path, precision_of(p));
  // A prepared map holds the tiles ready for the network; a point cloud is cut and sampled here.
  PointCloud map;
  localize::PreparedMap prepared;
  if (localize::looks_like_prepared_map(p.get("map"))) {
    prepared = localize::read_prepared_map(p.get("map"), net->config);
    if (mo.prior) prepared = localize::tiles_near(std::move(prepared), *mo.prior, mo.prior_radius);
    if (!overlay_tmp.empty()) map = localize::prepared_points(prepared);
  } else {
    if (!clouds) {  // the edge program: no point cloud readers
      TL_CHECK(fs::exists(p.get("map")), "map '" << p.get("map") << "': no such file");
      throw Error("'" + p.get("map") + "' is not a prepared map (this program reads only those: make one with " +
                  "`trafficloc map prepare`)");
    }
    map = command.read_point_cloud(p.get("map"));
    prepared = localize::prepare_map(net->config, map, mo);
  }
  const localize::Localization r = localize::localize(*net, image, K, prepared, lo);

  std::fputs(localize_summary(r, K.has_value()).c_str(), stdout);
  if (!json_tmp.empty()) {
    std::ofstream f(json_tmp);
    f << localize_json(r, K.has_value(), model_path).dump(2) << "\n";
    f.close();
    TL_CHECK(f.good(), "cannot write " << p.get("json"));
  }
  if (!overlay_tmp.empty()) write_png(overlay_tmp, localize::overlay_picture(image, map, r));
  outputs.commit();
  return r.verdict == "failed" ? 3 : 0;
}

}  // namespace trafficloc::cli
