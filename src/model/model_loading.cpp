#include "trafficloc/model/model_loading.hpp"

#include <cstdlib>
#include <filesystem>

#include "trafficloc/core/error.hpp"
#include "trafficloc/model/model_directories.hpp"
#include "trafficloc/nn/checkpoint.hpp"
#include "trafficloc/nn/model_file.hpp"

namespace trafficloc::model {

std::unique_ptr<TrafficLocNet> load_model(Backend& backend, const std::string& path) {
  const nn::ModelFileContents file = nn::read_model_file(path);
  TL_CHECK(file.kind == "weights" || file.kind == "checkpoint",
           path << ": a model file of kind '" << file.kind << "', expected weights");
  ModelConfig config;
  try {
    config = model_config_from_json(file.config_json);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  std::vector<nn::TensorRecord> records;
  std::int64_t file_values = 0;
  for (const nn::TensorRecord& r : file.tensors)
    if (r.name.rfind("optimizer.", 0) != 0) {  // not a checkpoint's optimizer state
      records.push_back(r);
      file_values += std::int64_t(r.values.size());
    }
  // The network the config describes may hold no more values than the file's tensors (a few
  // hundred bytes of JSON could otherwise ask for gigabytes); the exact names and shapes are
  // compared once it is built.
  // A checkpoint leaves the frozen backbone out: the model rebuilds it (bounded all the same).
  const std::int64_t omitted = file.kind == "checkpoint" ? nn::omitted_frozen_values(file.state_json) : 0;
  TL_CHECK(omitted <= (std::int64_t{1} << 26), path << ": the checkpoint claims " << omitted << " omitted values");
  std::int64_t budget = file_values + omitted;
  std::unique_ptr<TrafficLocNet> net;
  try {
    net = std::make_unique<TrafficLocNet>(nn::Scope::root(backend, 0, &budget), config);
  } catch (const Error& e) {
    throw Error(path + ": its config does not describe its " + std::to_string(records.size()) + " tensors (" +
                std::to_string(file_values) + " values): " + e.what());
  }
  try {
    if (file.kind == "checkpoint") records = nn::with_omitted_frozen(std::move(records), file.state_json, *net, path);
    nn::load_weights(*net, records);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  net->train(false);
  return net;
}

std::string default_model_path() {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("TRAFFICLOC_MODEL")) return env;
  for (const fs::path& d : model_directories()) candidates.push_back(d / "trafficloc_edge.model");
  for (const fs::path& p : candidates)
    if (fs::exists(p)) return p.string();
  throw Error(
      "no model file given and the default models/trafficloc_edge.model was not found beside the executable, "
      "in the installed share/trafficloc/models or in the source tree (use --model FILE or set TRAFFICLOC_MODEL)");
}

void save_model(const TrafficLocNet& net, const std::string& path, bool fp16) {
  nn::ModelFileContents w{"weights", to_json(net.config), nn::snapshot(net), ""};
  nn::write_model_file(path, w, fp16 ? nn::Storage::f16 : nn::Storage::f32);
}

}  // namespace trafficloc::model
