#pragma once
// Adam / AdamW over a list of parameters; the update runs as a kernel on the parameters'
// backend, the learning rate (and its schedule, nn/schedule.hpp) lives on the host.
#include <cstdint>
#include <vector>

#include "trafficloc/tensor/optim.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::nn {

using AdamOptions = tensor::AdamHyper;

class Adam {
 public:
  Adam(std::vector<tensor::Tensor> parameters, AdamOptions options);
  // Applies one update with the current gradients (parameters without a gradient are skipped).
  void step();
  void zero_grad();
  void set_lr(float lr) { options_.lr = lr; }
  float lr() const { return options_.lr; }
  // Per-parameter multipliers of the learning rate (one per parameter, construction order;
  // all 1 unless set), e.g. a larger rate for parts that join a settled model at zero.
  void set_lr_scales(std::vector<float> scales);
  const std::vector<float>& lr_scales() const { return lr_scales_; }
  int64_t steps() const { return t_; }

  // State for checkpoints: the parameters, first and second moments (one per parameter, in
  // construction order) and the step count.
  const std::vector<tensor::Tensor>& parameters() const { return params_; }
  const std::vector<tensor::Tensor>& moments_m() const { return m_; }
  const std::vector<tensor::Tensor>& moments_v() const { return v_; }
  // Uploads saved moments in place (counts and sizes must match the parameters) and the step.
  void restore(const std::vector<std::vector<float>>& m, const std::vector<std::vector<float>>& v,
               int64_t t);

 private:
  std::vector<tensor::Tensor> params_, m_, v_;
  std::vector<float> lr_scales_;
  AdamOptions options_;
  int64_t t_ = 0;
};

}  // namespace trafficloc::nn
