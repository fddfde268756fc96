// `trafficloc localize`: one camera image and a map (point cloud or prepared map) in, the camera
// pose (and pictures) out.
#include "command.hpp"
#include "localize_command.hpp"
#include "trafficloc/geometry/point_cloud_io.hpp"

namespace trafficloc::cli {
namespace {

int run_localize(const Args& args) {
  return run_localize_command(args,
                              {"trafficloc localize", [](const std::string& path) { return read_point_cloud(path); }});
}

}  // namespace

TRAFFICLOC_COMMAND(localize, "localize", "localize a camera image in a LiDAR map (pose, verdict, overlay picture)", run_localize);

}  // namespace trafficloc::cli
