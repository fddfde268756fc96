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
              {{"out", "PNG to write (default RUN/curves.png)", true, ""}});
  if (!p.parse(args)) return 0;
  if (p.positional().size() != 1) throw UsageError("expected one run folder");
  const std::filesystem::path run = p.positional()[0];
  const std::string path = p.get("out").empty() ? (run / "curves.png").string() : p.get("out");
  train::plot_training_curves((run / "log.csv").string(), path);
  std::printf("wrote %s\n", path.c_str());
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(train_plot, "train plot", "the loss curves of a training run as a PNG", run_train_plot);

}  // namespace trafficloc::cli
