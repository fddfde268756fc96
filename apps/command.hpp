#pragma once
// Subcommand registry of the `trafficloc` CLI. Each cmd_*.cpp defines its commands with
//   TRAFFICLOC_COMMAND(bench_gemm, "bench gemm", "GEMM on Vulkan and CPU", run_bench_gemm);
// A command's name may have several words ("bench gemm"); the longest matching prefix of the
// arguments selects it and the remaining arguments are passed to it.
#include <functional>
#include <string>
#include <vector>

namespace trafficloc::cli {

using Args = std::vector<std::string>;

struct Command {
  std::string name;     // "devices", "bench gemm"
  std::string summary;  // one line for the top-level --help
  std::function<int(const Args&)> run;
};

std::vector<Command>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string summary, std::function<int(const Args&)> run) {
    command_registry().push_back({std::move(name), std::move(summary), std::move(run)});
  }
};

}  // namespace trafficloc::cli

#define TRAFFICLOC_COMMAND(id, name, summary, fn) \
  static const ::trafficloc::cli::CommandRegistrar trafficloc_command_##id{name, summary, fn}
