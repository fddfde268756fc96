// Fuzz entries of the network files: model files and checkpoints, the TF.js importer.
#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>

#include "entry_support.hpp"
#include "fuzz_entries.hpp"
#include "tiny_models.hpp"
#include "trafficloc/backbone/mobilenet_backbone.hpp"
#include "trafficloc/backbone/tfjs_graph.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/localize/map_file.hpp"
#include "trafficloc/model/config.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/nn/checkpoint.hpp"
#include "trafficloc/nn/model_file.hpp"

namespace trafficloc::fuzz {
namespace {

cpu::CpuBackend& backend() {
  static cpu::CpuBackend be(1);
  return be;
}

// Networks the model-file entry builds from a file's config: every size the config may ask for
// (the reader charges the network against the file's own tensors and the config's bounds, so a
// large config is refused before it allocates), with the scratch backbone (the pretrained one
// reads models/centernet, which is not the file under test).
bool buildable(const model::ModelConfig& c) { return c.backbone == "scratch"; }

// A prepared map is read for the network input its own header names (within small bounds, as
// the commands would with a model of that size), so its records get checked, not only its kind.
void read_prepared_map_file(const std::string& path, const nn::ModelFileContents& c) {
  const auto h = nlohmann::json::parse(c.config_json, nullptr, false);
  model::ModelConfig config;
  for (auto [key, field] : {std::pair{"points", &config.points}, {"groups", &config.groups}, {"knn", &config.knn}}) {
    if (!h.is_object() || !h.contains(key) || !h[key].is_number_integer()) break;
    *field = int(std::clamp<std::int64_t>(h[key].get<std::int64_t>(), 0, 1 << 14));
  }
  (void)localize::read_prepared_map(path, config);
}

bool read_model(const std::uint8_t* data, std::size_t size) {
  const std::string path = write_file("model.tlm", data, size);
  return guarded([&] {
    const nn::ModelFileContents c = nn::read_model_file(path);
    if (c.kind == localize::kPreparedMapKind) return read_prepared_map_file(path, c);
    if (c.kind == "checkpoint") {
      TinyCheckpointModel net(nn::Scope::root(backend(), 1));
      nn::Adam adam(net.parameters(), nn::AdamOptions{});
      (void)nn::load_checkpoint(path, net, adam);
      return;
    }
    if (c.kind == "weights" && !buildable(model::model_config_from_json(c.config_json))) return;
    (void)model::load_model(backend(), path);
  });
}

}  // namespace

bool parse_model_file(const std::uint8_t* data, std::size_t size) {
  bool ok = read_model(data, size);
  const std::string first_error = g_last_error;
  if (size >= 32) {
    std::uint64_t stored = 0;
    std::memcpy(&stored, data + size - 8, 8);
    const std::uint64_t actual = nn::fnv1a64(data, size - 8);
    if (stored != actual) {
      std::vector<std::uint8_t> repaired(data, data + size);
      std::memcpy(repaired.data() + size - 8, &actual, 8);
      ok = read_model(repaired.data(), size) || ok;
    }
  }
  g_last_error = ok ? "" : first_error;
  return ok;
}

bool parse_tfjs(const std::uint8_t* data, std::size_t size) {
  const auto* nul = size ? static_cast<const std::uint8_t*>(std::memchr(data, 0, size)) : nullptr;
  const std::size_t json_bytes = nul ? std::size_t(nul - data) : size;
  const std::string json = write_file("centernet.json", data, json_bytes);
  std::error_code ec;
  if (nul) write_file("w.bin", nul + 1, size - json_bytes - 1);
  else std::filesystem::remove(scratch_dir() / "w.bin", ec);
  const bool loaded = guarded([&] { (void)backbone::TfjsGraph::load(json); });
  if (loaded) {
    // The import walks the graph's nodes and weights; most small graphs stop at a missing node.
    guarded([&] { backbone::MobileNetV3Backbone net(nn::Scope::root(backend(), 0), scratch_dir().string()); });
    g_last_error.clear();
  }
  return loaded;
}

const std::vector<std::string>& model_target_names() {
  static const std::vector<std::string> names = {"model_file", "tfjs"};
  return names;
}

}  // namespace trafficloc::fuzz
