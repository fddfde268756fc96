#include "trafficloc/nn/checkpoint.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "trafficloc/core/error.hpp"

namespace trafficloc::nn {
namespace {

const std::string kReserved = "optimizer.";
const std::string kFirst = "optimizer.m.", kSecond = "optimizer.v.", kStep = "optimizer.t";
constexpr int64_t kMaxStep = int64_t{1} << 24;  // the step count travels as an exact float

// The model name of each optimizer parameter. Adam holds copies of the model's tensors, so
// they are matched by storage, which keeps the names right whatever order Adam was given.
std::vector<std::string> optimizer_names(const Module& model, const Adam& optimizer, const std::string& where) {
  std::map<std::pair<const Buffer*, int64_t>, const Module::Named*> by_storage;
  const std::vector<Module::Named> named = model.named_parameters();
  for (const Module::Named& n : named) by_storage[{n.tensor->buffer().get(), n.tensor->offset()}] = &n;
  std::vector<std::string> out;
  std::unordered_set<std::string> seen;
  const std::vector<Tensor>& params = optimizer.parameters();
  for (std::size_t i = 0; i < params.size(); ++i) {
    const auto it = by_storage.find({params[i].buffer().get(), params[i].offset()});
    TL_CHECK(it != by_storage.end() && it->second->tensor->shape() == params[i].shape(),
             where << ": optimizer parameter " << i << " is not a parameter of the model");
    TL_CHECK(seen.insert(it->second->name).second,
             where << ": the optimizer holds parameter '" << it->second->name << "' twice");
    out.push_back(it->second->name);
  }
  return out;
}

// Frozen parameters (the pretrained backbone) are not saved: the model rebuilds them from their
// own files. The state records how many there were and a hash of their values, so a resume with
// other backbone files is refused instead of continuing from a different network.
const char* const kFrozenKey = "frozen_parameters_omitted";

bool is_frozen_parameter(const Module::Named& n) { return !n.tensor->requires_grad(); }

nlohmann::json frozen_record(const Module& model) {
  std::size_t tensors = 0, values = 0;
  std::uint64_t hash = fnv1a64(nullptr, 0);
  for (const Module::Named& n : model.named_parameters()) {
    if (!is_frozen_parameter(n)) continue;
    const std::vector<float> v = n.tensor->to_host();
    hash = fnv1a64(n.name.data(), n.name.size(), hash);
    hash = fnv1a64(v.data(), v.size() * sizeof(float), hash);
    ++tensors;
    values += v.size();
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return {{"tensors", tensors}, {"values", values}, {"fnv1a64", hex}};
}

}  // namespace

std::vector<TensorRecord> with_omitted_frozen(std::vector<TensorRecord> weights, const std::string& state_json,
                                              const Module& model, const std::string& where) {
  const nlohmann::json state = state_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(state_json);
  if (!state.is_object() || !state.contains(kFrozenKey)) return weights;
  const nlohmann::json here = frozen_record(model);
  TL_CHECK(state[kFrozenKey] == here, where << ": its frozen parameters (" << state[kFrozenKey].dump()
                                            << ") differ from the model's (" << here.dump()
                                            << "): use the backbone files it was trained with");
  std::unordered_set<std::string> in_file;
  for (const TensorRecord& w : weights) in_file.insert(w.name);
  for (TensorRecord& r : snapshot(model))
    if (!in_file.count(r.name)) weights.push_back(std::move(r));
  return weights;
}

std::int64_t omitted_frozen_values(const std::string& state_json) {
  const nlohmann::json state = nlohmann::json::parse(state_json.empty() ? "{}" : state_json, nullptr, false);
  if (!state.is_object() || !state.contains(kFrozenKey)) return 0;
  const nlohmann::json& v = state[kFrozenKey];
  return v.is_object() && v.contains("values") && v["values"].is_number_unsigned() ? v["values"].get<std::int64_t>()
                                                                                   : 0;
}

void save_checkpoint(const std::string& path, const Module& model, const Adam& optimizer,
                     const std::string& config_json, const std::string& state_json) {
  const std::string where = "checkpoint '" + path + "'";
  nlohmann::json state = state_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(state_json);
  TL_CHECK(state.is_object() && !state.contains(kFrozenKey),
           where << ": the training state must be a JSON object without '" << kFrozenKey << "'");
  state[kFrozenKey] = frozen_record(model);
  std::vector<TensorRecord> weights;
  const std::vector<Module::Named> params = model.named_parameters();
  std::unordered_set<std::string> frozen;
  for (const Module::Named& n : params)
    if (is_frozen_parameter(n)) frozen.insert(n.name);
  for (TensorRecord& r : snapshot(model))
    if (!frozen.count(r.name)) weights.push_back(std::move(r));
  ModelFileContents c{"checkpoint", config_json, std::move(weights), state.dump()};
  for (const TensorRecord& r : c.tensors)
    TL_CHECK(r.name.rfind(kReserved, 0) != 0,
             where << ": model tensor '" << r.name << "' uses the reserved prefix '" << kReserved << "'");
  const std::vector<std::string> names = optimizer_names(model, optimizer, where);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Tensor& m = optimizer.moments_m()[i];
    c.tensors.push_back({kFirst + names[i], m.shape(), m.to_host()});
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Tensor& v = optimizer.moments_v()[i];
    c.tensors.push_back({kSecond + names[i], v.shape(), v.to_host()});
  }
  TL_CHECK(optimizer.steps() <= kMaxStep, where << ": step count " << optimizer.steps() << " above " << kMaxStep);
  c.tensors.push_back({kStep, {1}, {static_cast<float>(optimizer.steps())}});
  write_model_file(path, c, Storage::f32);
}

std::string load_checkpoint(const std::string& path, Module& model, Adam& optimizer) {
  const std::string where = "checkpoint '" + path + "'";
  ModelFileContents c = read_model_file(path);
  TL_CHECK(c.kind == "checkpoint", where << ": the file holds '" << c.kind << "', not a checkpoint");
  std::vector<TensorRecord> weights;
  std::unordered_map<std::string, TensorRecord> saved;  // the optimizer's records
  for (TensorRecord& r : c.tensors) {
    if (r.name.rfind(kReserved, 0) == 0) saved.emplace(r.name, std::move(r));
    else weights.push_back(std::move(r));
  }

  // Check the optimizer's part before touching anything, load_weights checks the model's.
  const std::vector<std::string> names = optimizer_names(model, optimizer, where);
  std::vector<std::vector<float>> m, v;
  for (const auto& [prefix, out] : {std::pair{&kFirst, &m}, std::pair{&kSecond, &v}}) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto it = saved.find(*prefix + names[i]);
      TL_CHECK(it != saved.end(), where << ": missing tensor '" << *prefix + names[i] << "'");
      const Shape& want = optimizer.parameters()[i].shape();
      TL_CHECK(it->second.shape == want, "tensor '" << it->first << "': file has " << shape_text(it->second.shape)
                                                    << ", model wants " << shape_text(want));
      out->push_back(std::move(it->second.values));
    }
  }
  const auto step = saved.find(kStep);
  TL_CHECK(step != saved.end() && step->second.values.size() == 1, where << ": missing tensor '" << kStep << "'");
  const float t = step->second.values[0];
  TL_CHECK(t >= 0 && t <= static_cast<float>(kMaxStep) && std::floor(t) == t,
           where << ": step count " << t << " is not a valid step");
  TL_CHECK(saved.size() == 2 * names.size() + 1,
           where << ": " << saved.size() << " optimizer tensors for " << names.size()
                 << " parameters (the optimizer does not match the one saved)");

  weights = with_omitted_frozen(std::move(weights), c.state_json, model, where);
  nlohmann::json state = c.state_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(c.state_json);
  if (state.is_object()) state.erase(kFrozenKey);
  load_weights(model, weights);
  optimizer.restore(m, v, static_cast<int64_t>(t));
  return state.dump();
}

}  // namespace trafficloc::nn
