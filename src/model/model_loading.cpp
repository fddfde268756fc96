#include "trafficloc/model/model_loading.hpp"

#include <cstdlib>
#include <filesystem>

#include "trafficloc/core/error.hpp"
#include "trafficloc/model/model_directories.hpp"
#include "trafficloc/nn/checkpoint.hpp"
#include "trafficloc/nn/model_file.hpp"

namespace trafficloc::model {

Precision precision_from_string(const std::string& name) {
  if (name == "auto") return Precision::automatic;
  if (name == "fp32") return Precision::fp32;
  if (name == "fp16") return Precision::fp16;
  throw Error("precision must be auto, fp32 or fp16, not '" + name + "'");
}

const char* to_string(Precision p) {
  switch (p) {
    case Precision::automatic:
      return "auto";
    case Precision::fp32:
      return "fp32";
    case Precision::fp16:
      return "fp16";
  }
  return "?";
}

tensor::DType inference_storage(const Backend& backend, Precision precision) {
  if (precision == Precision::fp16)
    TL_CHECK(backend.supports_f16_storage(),
             "precision fp16: " << backend.name()
                                << " has no fp16 storage (a Vulkan device with 16-bit storage "
                                   "buffers is needed; use --precision fp32 or auto)");
  const bool f16 = precision == Precision::fp16 || (precision == Precision::automatic && backend.prefers_f16_storage());
  return f16 ? tensor::DType::F16 : tensor::DType::F32;
}

std::unique_ptr<TrafficLocNet> load_model(Backend& backend, const std::string& path, Precision precision) {
  const tensor::DType storage = inference_storage(backend, precision);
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
  net->set_storage(storage);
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
