#include "trafficloc/nn/module.hpp"

#include <random>

#include "trafficloc/core/error.hpp"

namespace trafficloc::nn {

std::uint64_t path_seed(const std::string& path, std::uint64_t seed) {
  std::uint64_t h = 1469598103934665603ull ^ (seed * 0x9E3779B97F4A7C15ull);
  for (unsigned char c : path) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

Module::Module(const Scope& scope)
    : backend_(scope.backend), value_budget_(scope.value_budget), path_(scope.path), seed_(scope.seed) {
  TL_CHECK(backend_ != nullptr, "module '" << path_ << "': no backend");
  if (scope.parent) {
    const std::string& base = scope.parent->path_;
    const std::string local = base.empty() ? path_ : path_.substr(base.size() + 1);
    scope.parent->children_.push_back({local, this});
  }
}

Scope Module::child(const std::string& name) {
  TL_CHECK(!name.empty(), "module '" << path_ << "': a sub-module needs a name");
  return {backend_, path_.empty() ? name : path_ + "." + name, seed_, this, value_budget_};
}

void Module::charge(const std::string& name, std::int64_t values) {
  if (!value_budget_) return;
  TL_CHECK(values <= *value_budget_, "the network would need more than the "
                                         << *value_budget_ << " values left at '"
                                         << (path_.empty() ? name : path_ + "." + name) << "' (" << values
                                         << " values)");
  *value_budget_ -= values;
}

void Module::parameter(Tensor& member, const std::string& name, Shape shape, Init init) {
  const std::string full = path_.empty() ? name : path_ + "." + name;
  charge(name, tensor::numel_of(shape));
  std::vector<float> values(static_cast<std::size_t>(tensor::numel_of(shape)), init.value);
  std::mt19937_64 rng(path_seed(full, seed_));
  if (init.kind == Init::Kind::uniform) {
    std::uniform_real_distribution<float> u(-init.value, init.value);
    for (float& v : values) v = u(rng);
  } else if (init.kind == Init::Kind::normal) {
    std::normal_distribution<float> n(0.f, init.value);
    for (float& v : values) v = n(rng);
  }
  member = Tensor::from_host(*backend_, std::move(shape), std::span<const float>(values));
  member.requires_grad_();
  parameters_.push_back({name, &member});
}

void Module::buffer(Tensor& member, const std::string& name, Tensor value) {
  charge(name, value.numel());
  member = std::move(value);
  buffers_.push_back({name, &member});
}

void Module::collect(std::vector<Named>& out, bool params) const {
  const std::string prefix = path_.empty() ? "" : path_ + ".";
  for (const Entry& e : params ? parameters_ : buffers_) out.push_back({prefix + e.name, e.tensor});
  for (const auto& [name, m] : children_) m->collect(out, params);
}

std::vector<Module::Named> Module::named_parameters() const {
  std::vector<Named> out;
  collect(out, true);
  return out;
}

std::vector<Module::Named> Module::named_buffers() const {
  std::vector<Named> out;
  collect(out, false);
  return out;
}

std::vector<Tensor> Module::parameters() const {
  std::vector<Tensor> out;
  for (const Named& n : named_parameters())
    if (n.tensor->requires_grad()) out.push_back(*n.tensor);
  return out;
}

std::int64_t Module::parameter_count() const {
  std::int64_t n = 0;
  for (const Named& p : named_parameters()) n += p.tensor->numel();
  return n;
}

void Module::train(bool on) {
  training_ = on;
  for (auto& [name, m] : children_) m->train(on);
}

void Module::set_storage(tensor::DType dtype) {
  TL_CHECK(dtype == tensor::DType::F32 || dtype == tensor::DType::F16,
           "module '" << path_ << "': storage must be f32 or f16, not " << tensor::to_string(dtype));
  if (dtype != tensor::DType::F32) set_frozen(true);
  convert_storage(dtype);
}

void Module::convert_storage(tensor::DType dtype) {
  if (keeps_f32_) dtype = tensor::DType::F32;
  for (const std::vector<Entry>* list : {&parameters_, &buffers_})
    for (const Entry& e : *list)
      if (e.tensor->defined() && e.tensor->dtype() != dtype && e.tensor->dtype() != tensor::DType::I32)
        *e.tensor = e.tensor->to(*backend_, dtype);
  storage_ = dtype;
  for (auto& [name, m] : children_) m->convert_storage(dtype);
}

Tensor Module::host_tensor(Shape shape, std::span<const float> values) const {
  return Tensor::from_host_as(*backend_, std::move(shape), values, storage_);
}

void Module::set_frozen(bool frozen) {
  for (const Named& p : named_parameters()) {
    if (frozen) *p.tensor = p.tensor->detach();
    else if (!p.tensor->requires_grad()) p.tensor->requires_grad_();
  }
}

}  // namespace trafficloc::nn
