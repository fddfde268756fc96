#include "trafficloc/runtime.hpp"

namespace trafficloc {

const char* runtime_version() { return TRAFFICLOC_VERSION; }

}  // namespace trafficloc
