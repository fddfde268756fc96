#pragma once
// The autograd tape. While gradients are wanted, every op whose inputs require gradients
// appends an entry (its inputs, outputs and a backward function). backward() walks the tape in
// reverse, runs the backward kernels and accumulates gradients into the leaves
// (requires_grad_() tensors: the parameters). Under NoGradGuard nothing is recorded, so
// intermediates are freed as soon as the caller drops them.
//
// Host losses: bring a tensor to the host (to_host()), compute a loss and its gradient there,
// upload the gradient and seed backward({{tensor, gradient}}): the rest runs on the device.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

struct AutogradMeta {
  Tensor grad;       // accumulated gradient (never modified in place)
  bool leaf = true;  // leaves keep their gradient after backward()
};

bool grad_enabled();

class NoGradGuard {
 public:
  NoGradGuard();
  ~NoGradGuard();
  NoGradGuard(const NoGradGuard&) = delete;
  NoGradGuard& operator=(const NoGradGuard&) = delete;

 private:
  bool previous_;
};

// Backward of one op: gradients of its outputs in, gradients of its inputs out (an undefined
// Tensor where an input needs none). Output gradients are always defined (zeros if unused).
using BackwardFn = std::function<std::vector<Tensor>(const std::vector<Tensor>& grad_outputs)>;

// True when grad mode is on and any input requires a gradient.
bool should_record(std::initializer_list<const Tensor*> inputs);
bool should_record(const std::vector<Tensor>& inputs);
// Appends an entry and marks the outputs as requiring gradients (non-leaf).
void record(const char* name, std::vector<Tensor> inputs, std::vector<Tensor*> outputs,
            BackwardFn backward);

// Runs the tape backward from the seeds (tensor, gradient of the objective with respect to
// it), accumulates leaf gradients, then clears the tape. An undefined gradient seeds ones.
void backward(const std::vector<std::pair<Tensor, Tensor>>& seeds);
inline void backward(const Tensor& output, const Tensor& grad_output = {}) {
  backward({{output, grad_output}});
}

// Drops every recorded entry (and the intermediates they keep alive) without running them.
void clear_tape();
std::size_t tape_size();

}  // namespace trafficloc::tensor
