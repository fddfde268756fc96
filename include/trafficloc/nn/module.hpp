#pragma once
// Modules: a tree of named sub-modules and parameters ("fusion.blocks.2.cross.q.weight"), like
// torch.nn.Module. A module is built from a Scope (its backend, its dotted path, the model's
// seed); every parameter is initialised from a seed derived from its full path, so adding a
// layer elsewhere never changes another layer's initial weights and no seed is hand-numbered.
//
//   struct Block : Module {
//     Block(const Scope& s, int64_t dim) : Module(s), fc(child("fc"), dim, dim) {
//       parameter(scale, "scale", {dim}, Init::constant(1.f));
//     }
//     Linear fc;
//     Tensor scale;
//   };
//   Block net(Scope::root(backend, /*seed=*/1), 64);
//   net.named_parameters();   // {"fc.weight", ...}, {"fc.bias", ...}, {"scale", ...}
//
// Modules are neither copyable nor movable (the tree holds pointers to members); keep several
// in std::vector<std::unique_ptr<...>> and name them "blocks.0", "blocks.1", ...
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "trafficloc/core/backend.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::nn {

using tensor::Shape;
using tensor::Tensor;

class Module;

struct Scope {
  Backend* backend = nullptr;
  std::string path;        // dotted path from the root, "" for the root itself
  std::uint64_t seed = 0;  // the model's seed
  Module* parent = nullptr;
  // When set, every parameter and buffer of the tree is charged against it (values) before its
  // memory is taken, and one that does not fit throws: a model file's config cannot make the
  // reader build a network larger than the file's own tensors (nullptr: no limit).
  std::int64_t* value_budget = nullptr;
  static Scope root(Backend& backend, std::uint64_t seed, std::int64_t* value_budget = nullptr) {
    return {&backend, "", seed, nullptr, value_budget};
  }
};

// Initial values of a parameter.
struct Init {
  enum class Kind { uniform, normal, constant } kind = Kind::constant;
  float value = 0.f;  // bound (uniform), standard deviation (normal) or the constant
  static Init uniform(float bound) { return {Kind::uniform, bound}; }
  static Init normal(float stddev) { return {Kind::normal, stddev}; }
  static Init constant(float v) { return {Kind::constant, v}; }
};

// 64-bit FNV-1a of the text mixed with the seed: the per-parameter initialisation seed.
std::uint64_t path_seed(const std::string& path, std::uint64_t seed);

class Module {
 public:
  explicit Module(const Scope& scope);
  virtual ~Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  const std::string& path() const { return path_; }
  Backend& backend() const { return *backend_; }
  std::uint64_t seed() const { return seed_; }
  // The scope of a sub-module called `name`; the sub-module registers itself with this one.
  Scope child(const std::string& name);

  struct Named {
    std::string name;  // full dotted path
    Tensor* tensor;    // the member holding it
  };
  // Depth-first, in registration order.
  std::vector<Named> named_parameters() const;
  std::vector<Named> named_buffers() const;
  std::vector<Tensor> parameters() const;  // those that require gradients (not frozen)
  std::int64_t parameter_count() const;    // values in all parameters, frozen included
  // Training mode (dropout-free network: it switches the heads' training-only behaviour).
  void train(bool on = true);
  bool training() const { return training_; }
  // Frozen parameters stop requiring gradients (the optimizer and backward skip them).
  void set_frozen(bool frozen);
  // Stores every parameter and buffer of the tree as `dtype` (F32, or F16 on a backend with
  // fp16 storage: inference only, the parameters stop requiring gradients), and so every
  // tensor the modules build from host data (host_tensor): the activations follow.
  void set_storage(tensor::DType dtype);
  tensor::DType storage() const { return storage_; }
  // This module and its sub-modules stay f32 whatever set_storage asks of the tree: layers
  // whose outputs are read as numbers (similarities, soft-argmax windows, logits) and would
  // move with fp16's three significant digits. Linear and Conv2d convert their input.
  void keep_f32_storage() { keeps_f32_ = true; }
  // Host values uploaded in the tree's storage dtype.
  Tensor host_tensor(Shape shape, std::span<const float> values) const;

 protected:
  // Creates the parameter `member` (shape, initial values from the path seed) and registers it.
  void parameter(Tensor& member, const std::string& name, Shape shape, Init init);
  // A non-trainable tensor saved with the weights (e.g. running statistics, constants).
  void buffer(Tensor& member, const std::string& name, Tensor value);

 private:
  struct Entry {
    std::string name;  // local name
    Tensor* tensor;
  };
  void collect(std::vector<Named>& out, bool parameters) const;
  void charge(const std::string& name, std::int64_t values);
  void convert_storage(tensor::DType dtype);
  Backend* backend_;
  std::int64_t* value_budget_;
  std::string path_;
  std::uint64_t seed_;
  bool training_ = true;
  bool keeps_f32_ = false;
  tensor::DType storage_ = tensor::DType::F32;
  std::vector<std::pair<std::string, Module*>> children_;
  std::vector<Entry> parameters_, buffers_;
};

}  // namespace trafficloc::nn
