#include "trafficloc/nn/checkpoint.hpp"

#include <cmath>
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

}  // namespace

void save_checkpoint(const std::string& path, const Module& model, const Adam& optimizer,
                     const std::string& config_json, const std::string& state_json) {
  const std::string where = "checkpoint '" + path + "'";
  ModelFileContents c{"checkpoint", config_json, snapshot(model), state_json};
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

  load_weights(model, weights);
  optimizer.restore(m, v, static_cast<int64_t>(t));
  return c.state_json;
}

}  // namespace trafficloc::nn
