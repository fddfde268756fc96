// trafficloc-localize: the edge runtime's program, for a traffic cabinet. A model file, a
// prepared map (trafficloc map prepare) and one camera image in, the pose out, exactly as
// `trafficloc localize` does; it links only the runtime library (no PCL, Embree, generator or
// training code), so it reads prepared maps, not point clouds.
#include <iostream>
#include <string>
#include <vector>

#include "args.hpp"
#include "localize_command.hpp"

int main(int argc, char** argv) {
  using namespace trafficloc::cli;
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    return run_localize_command(args, {"trafficloc-localize", {}});
  } catch (const UsageError& e) {
    std::cerr << "trafficloc-localize: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "trafficloc-localize: error: " << e.what() << "\n";
    return 1;
  }
}
