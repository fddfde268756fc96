#pragma once
// Where the shipped files (models/trafficloc_edge.model, models/centernet/) are looked for, in
// order: beside the executable's folder (a build in the source tree: build/../models), the
// installed share folder next to the executable (bin/../share/trafficloc/models) and next to
// the runtime library (lib/../share/trafficloc/models, for programs linking the installed
// library), and the source tree the library was built from.
#include <filesystem>
#include <vector>

namespace trafficloc::model {

std::vector<std::filesystem::path> model_directories();

}  // namespace trafficloc::model
