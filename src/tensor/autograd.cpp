#include "trafficloc/tensor/autograd.hpp"

#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/elementwise.hpp"

namespace trafficloc::tensor {

namespace {

struct TapeEntry {
  const char* name;
  std::vector<Tensor> inputs;
  std::vector<std::shared_ptr<AutogradMeta>> outputs;
  std::vector<Shape> output_shapes;
  BackwardFn backward;
};

struct Tape {
  std::vector<TapeEntry> entries;
  bool grad_enabled = true;
};

Tape& tape() {
  thread_local Tape t;
  return t;
}

// Out of place, so a gradient tensor shared between two slots is never modified.
void accumulate(AutogradMeta& meta, const Tensor& g) {
  if (!meta.grad.defined()) {
    meta.grad = g.detach();
  } else {
    TL_CHECK(meta.grad.shape() == g.shape(), "autograd: gradient shape " << to_string(g.shape())
                                             << " does not match " << to_string(meta.grad.shape()));
    meta.grad = add(meta.grad, g);
  }
}

}  // namespace

bool grad_enabled() { return tape().grad_enabled; }

NoGradGuard::NoGradGuard() : previous_(tape().grad_enabled) { tape().grad_enabled = false; }
NoGradGuard::~NoGradGuard() { tape().grad_enabled = previous_; }

bool should_record(std::initializer_list<const Tensor*> inputs) {
  if (!grad_enabled()) return false;
  for (const Tensor* t : inputs)
    if (t && t->defined() && t->requires_grad()) return true;
  return false;
}

bool should_record(const std::vector<Tensor>& inputs) {
  if (!grad_enabled()) return false;
  for (const Tensor& t : inputs)
    if (t.defined() && t.requires_grad()) return true;
  return false;
}

void record(const char* name, std::vector<Tensor> inputs, std::vector<Tensor*> outputs,
            BackwardFn backward) {
  TapeEntry e;
  e.name = name;
  e.inputs = std::move(inputs);
  for (Tensor* out : outputs) {
    auto meta = std::make_shared<AutogradMeta>();
    meta->leaf = false;
    out->set_autograd_meta(meta);
    e.outputs.push_back(meta);
    e.output_shapes.push_back(out->shape());
  }
  e.backward = std::move(backward);
  tape().entries.push_back(std::move(e));
}

void backward(const std::vector<std::pair<Tensor, Tensor>>& seeds) {
  NoGradGuard no_grad;
  for (const auto& [t, g] : seeds) {
    TL_CHECK(t.defined() && t.requires_grad(),
             "backward: the seed tensor does not require gradients (nothing recorded it)");
    if (g.defined()) {
      TL_CHECK(g.shape() == t.shape(), "backward: seed gradient shape " << to_string(g.shape())
                                       << " does not match " << to_string(t.shape()));
      detail::check_same_backend(t, g, "backward");
      accumulate(*t.autograd_meta(), g.dtype() == t.dtype() ? g : g.to(t.backend(), t.dtype()));
    } else {
      accumulate(*t.autograd_meta(), Tensor::full(t.backend(), t.shape(), 1.0, t.dtype()));
    }
  }
  auto& entries = tape().entries;
  while (!entries.empty()) {
    TapeEntry e = std::move(entries.back());
    entries.pop_back();
    bool any = false;
    for (const auto& m : e.outputs) any = any || m->grad.defined();
    if (!any) continue;
    std::vector<Tensor> grads;
    for (std::size_t i = 0; i < e.outputs.size(); ++i) {
      Tensor g = e.outputs[i]->grad;
      if (!g.defined()) {
        // Zeros in the dtype/backend of an input (all outputs share them).
        const Tensor& like = e.inputs.front();
        g = Tensor::zeros(like.backend(), e.output_shapes[i], like.dtype() == DType::I32 ? DType::F32 : like.dtype());
      }
      grads.push_back(std::move(g));
      e.outputs[i]->grad = Tensor();  // intermediates' gradients are freed once consumed
    }
    std::vector<Tensor> input_grads = e.backward(grads);
    TL_CHECK(input_grads.size() == e.inputs.size(),
             "autograd: backward of " << e.name << " returned " << input_grads.size()
                                      << " gradients for " << e.inputs.size() << " inputs");
    for (std::size_t i = 0; i < e.inputs.size(); ++i) {
      const Tensor& in = e.inputs[i];
      if (!in.defined() || !in.requires_grad() || !input_grads[i].defined()) continue;
      TL_CHECK(input_grads[i].shape() == in.shape(),
               "autograd: backward of " << e.name << " gave gradient " << to_string(input_grads[i].shape())
                                        << " for input " << i << " of shape " << to_string(in.shape()));
      accumulate(*in.autograd_meta(), input_grads[i]);
    }
  }
}

void clear_tape() { tape().entries.clear(); }
std::size_t tape_size() { return tape().entries.size(); }

}  // namespace trafficloc::tensor
