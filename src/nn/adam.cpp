#include "trafficloc/nn/adam.hpp"

#include "trafficloc/core/error.hpp"

namespace trafficloc::nn {

using tensor::Tensor;

Adam::Adam(std::vector<Tensor> parameters, AdamOptions options)
    : params_(std::move(parameters)), options_(options) {
  for (const Tensor& p : params_) {
    TL_CHECK(p.defined() && p.requires_grad(), "adam: every parameter must require gradients");
    m_.push_back(Tensor::zeros(p.backend(), p.shape(), p.dtype()));
    v_.push_back(Tensor::zeros(p.backend(), p.shape(), p.dtype()));
  }
}

void Adam::step() {
  ++t_;
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const Tensor g = params_[i].grad();
    if (g.defined()) tensor::adam_update(params_[i], g, m_[i], v_[i], options_, t_);
  }
}

void Adam::zero_grad() {
  for (Tensor& p : params_) p.zero_grad();
}

}  // namespace trafficloc::nn
