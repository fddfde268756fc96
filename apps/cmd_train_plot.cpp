// `trafficloc train plot RUN`: the loss curves of a training run as a PNG.
#include <cstdio>
#include <filesystem>

#include "args.hpp"
#include "command.hpp"
#include "trafficloc/train/curves.hpp"

namespace trafficloc::cli {
namespace {

int run_train_plot(const Args& args) {
  ArgParser p("trafficloc train plot RUN [--out FILE]\nDraws RUN/log.csv (loss terms over steps) into RUN/curves.png.",
              {{"out", "PNG to write (default RUN/curves.png)", true, ""}}, {1, 1, "one run folder"});
  if (!p.parse(args)) return 0;
  const std::filesystem::path run = p.positional()[0];
  const std::string path = p.get("out").empty() ? (run / "curves.png").string() : p.get("out");
  check_output_file(path, "out", true);
  StagedOutputs outputs;
  train::plot_training_curves((run / "log.csv").string(), outputs.staged(path));
  outputs.commit();
  std::printf("wrote %s\n", path.c_str());
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(train_plot, "train plot", "the loss curves of a training run as a PNG", run_train_plot);

}  // namespace trafficloc::cli
