#pragma once
// The localize command's work, shared by `trafficloc localize` and the edge runtime's own
// `trafficloc-localize` (apps/edge), which reads prepared maps only and so links no PCL.
#include <functional>
#include <string>
#include <vector>

#include "args.hpp"
#include "trafficloc/geometry/point_cloud.hpp"

namespace trafficloc::cli {

struct LocalizeCommand {
  std::string program;  // for the usage line: "trafficloc localize"
  // Reads a point cloud map (.pcd / .ply); empty: only prepared maps are accepted.
  std::function<PointCloud(const std::string&)> read_point_cloud;
};

// Parses the options (usage errors before any file is read), localizes, prints the summary,
// writes --json / --overlay; returns the exit code (3 when the verdict is failed).
int run_localize_command(const std::vector<std::string>& args, const LocalizeCommand& command);

}  // namespace trafficloc::cli
