// `trafficloc localize`: one camera image and a map in, the camera pose (and pictures) out.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "args.hpp"
#include "backend_choice.hpp"
#include "command.hpp"
#include "localize_report.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/point_cloud_io.hpp"
#include "trafficloc/localize/overlay.hpp"
#include "trafficloc/model/model_loading.hpp"

namespace trafficloc::cli {
namespace {

namespace fs = std::filesystem;

std::vector<double> parse_numbers(const std::string& text, const std::string& option) {
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find(',', pos), text.size());
    const std::string part = text.substr(pos, end - pos);
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size() || !std::isfinite(x))
      throw UsageError("--" + option + " expects comma-separated numbers, got '" + text + "'");
    v.push_back(x);
    pos = end + 1;
  }
  return v;
}

int run_localize(const Args& args) {
  ArgParser p(
      "trafficloc localize --map MAP.pcd|.ply --image CAM.png [--intrinsics fx,fy,cx,cy | --hfov DEG] [options]\n"
      "Localizes one camera image in a LiDAR map: prints the pose (T_cam_world, position, yaw/pitch/roll),\n"
      "the focal, inliers, reprojection error, time per stage and a verdict (ok / uncertain / failed).\n"
      "Without --intrinsics or --hfov the focal is estimated.",
      {{"map", "point cloud map (.pcd or .ply, metres, z up)", true, ""},
       {"image", "camera image (PNG or JPEG, any size)", true, ""},
       {"intrinsics", "fx,fy,cx,cy in pixels of the image", true, ""},
       {"hfov", "horizontal field of view in degrees (centred principal point)", true, ""},
       {"prior", "x,y[,radius]: only tiles within radius (default 50) metres of x,y", true, ""},
       {"model", "model file (default: the shipped models/trafficloc_edge.model)", true, ""},
       {"backend", "cpu or vulkan", true, "cpu"},
       {"device", "Vulkan device index or name substring", true, ""},
       {"threads", "CPU backend threads (0: all cores)", true, "0"},
       {"top-tiles", "tiles kept for the pose after ranking", true, "3"},
       {"json", "write the result as JSON to this file", true, ""},
       {"overlay", "write a picture (map projected with the pose, matches) to this PNG", true, ""},
       {"force", "overwrite existing --json / --overlay files", false, ""}});
  if (!p.parse(args)) return 0;
  if (!p.positional().empty()) throw UsageError("unexpected argument '" + p.positional()[0] + "'");
  if (p.get("map").empty() || p.get("image").empty()) throw UsageError("--map and --image are required");
  if (p.has("intrinsics") && p.has("hfov")) throw UsageError("give --intrinsics or --hfov, not both");
  for (const char* out : {"json", "overlay"})
    if (!p.get(out).empty() && fs::exists(p.get(out)) && !p.has("force"))
      throw UsageError(std::string("--") + out + " " + p.get(out) + " exists (use --force to overwrite)");
  const int top = p.get_int("top-tiles");
  if (top < 1) throw UsageError("--top-tiles must be positive");
  localize::MapOptions mo;
  if (p.has("prior")) {
    const std::vector<double> v = parse_numbers(p.get("prior"), "prior");
    if (v.size() < 2 || v.size() > 3 || (v.size() == 3 && v[2] <= 0)) throw UsageError("--prior expects x,y or x,y,radius (radius > 0)");
    mo.prior = Eigen::Vector2d(v[0], v[1]);
    if (v.size() == 3) mo.prior_radius = v[2];
  }

  const RgbImage image = read_png(p.get("image"));  // any format OpenCV decodes (PNG, JPEG)
  std::optional<Intrinsics> K;
  if (p.has("intrinsics")) {
    const std::vector<double> v = parse_numbers(p.get("intrinsics"), "intrinsics");
    if (v.size() != 4) throw UsageError("--intrinsics expects fx,fy,cx,cy");
    K = Intrinsics{v[0], v[1], v[2], v[3], image.width, image.height};
  } else if (p.has("hfov")) {
    const double deg = p.get_double("hfov");
    if (!(deg > 1 && deg < 179)) throw UsageError("--hfov expects degrees in (1, 179)");
    K = Intrinsics::from_hfov(image.width, image.height, deg * M_PI / 180);
  }
  if (K) localize::check_intrinsics(*K, image.width, image.height);  // before the slow steps
  const PointCloud map = read_point_cloud(p.get("map"));
  auto backend = make_backend(p.get("backend"), p.get("device"), p.get_int("threads"));
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");
  const auto net = model::load_model(*backend, model_path);
  const localize::PreparedMap prepared = localize::prepare_map(net->config, map, mo);
  localize::LocalizeOptions lo;
  lo.top_tiles = top;
  const localize::Localization r = localize::localize(*net, image, K, prepared, lo);

  std::fputs(localize_summary(r, K.has_value()).c_str(), stdout);
  if (!p.get("json").empty()) {
    std::ofstream f(p.get("json"));
    f << localize_json(r, K.has_value(), model_path).dump(2) << "\n";
    TL_CHECK(f.good(), "cannot write " << p.get("json"));
  }
  if (!p.get("overlay").empty()) write_png(p.get("overlay"), localize::overlay_picture(image, map, r));
  return r.verdict == "failed" ? 3 : 0;
}

}  // namespace

TRAFFICLOC_COMMAND(localize, "localize", "localize a camera image in a LiDAR map (pose, verdict, overlay picture)", run_localize);

}  // namespace trafficloc::cli
