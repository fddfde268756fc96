// `trafficloc model info` and `trafficloc model convert`: what a model file holds, and
// rewriting it (fp16 storage for shipping).
#include <cstdio>
#include <filesystem>

#include "args.hpp"
#include "command.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/nn/model_file.hpp"

namespace trafficloc::cli {
namespace {

int run_model_info(const Args& args) {
  ArgParser p("trafficloc model info FILE\nPrints a model file's kind, config and tensors (checks the checksum).", {},
              {1, 1, "one model file"});
  if (!p.parse(args)) return 0;
  const nn::ModelFileContents f = nn::read_model_file(p.positional()[0]);
  std::int64_t values = 0;
  for (const auto& t : f.tensors) values += std::int64_t(t.values.size());
  std::printf("kind    %s\nconfig  %s\ntensors %zu (%lld values)\n", f.kind.c_str(), f.config_json.c_str(), f.tensors.size(),
              (long long)values);
  if (!f.state_json.empty()) std::printf("state   %s\n", f.state_json.c_str());
  return 0;
}

int run_model_convert(const Args& args) {
  ArgParser p("trafficloc model convert --in FILE --out FILE [--fp16] [--force]\n"
              "Rewrites a model file (or a checkpoint's weights) as a weights file, fp16 with --fp16.",
              {{"in", "model file or checkpoint", true, ""},
               {"out", "weights file to write", true, ""},
               flag_option("fp16", "store the tensors as fp16"),
               flag_option("force", "overwrite --out")});
  if (!p.parse(args)) return 0;
  if (p.get("in").empty() || p.get("out").empty()) throw UsageError("--in and --out are required");
  check_output_file(p.get("out"), "out", p.has("force"));
  cpu::CpuBackend cpu(1);
  const auto net = model::load_model(cpu, p.get("in"));
  model::save_model(*net, p.get("out"), p.has("fp16"));
  std::printf("wrote %s (%lld parameters, %s)\n", p.get("out").c_str(), (long long)net->parameter_count(),
              p.has("fp16") ? "fp16" : "fp32");
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(model_info, "model info", "what a model file holds (kind, config, tensors)", run_model_info);
TRAFFICLOC_COMMAND(model_convert, "model convert", "rewrite a model file or checkpoint as weights (fp16 for shipping)", run_model_convert);

}  // namespace trafficloc::cli
