#include "trafficloc/nn/adam.hpp"

#include <cmath>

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
  lr_scales_.assign(params_.size(), 1.f);
}

void Adam::set_lr_scales(std::vector<float> scales) {
  TL_CHECK(scales.size() == params_.size(),
           "adam: " << scales.size() << " learning-rate scales for " << params_.size() << " parameters");
  for (float s : scales) TL_CHECK(std::isfinite(s) && s > 0, "adam: a learning-rate scale must be > 0, got " << s);
  lr_scales_ = std::move(scales);
}

void Adam::step() {
  ++t_;
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const Tensor g = params_[i].grad();
    if (!g.defined()) continue;
    AdamOptions scaled = options_;
    scaled.lr *= lr_scales_[i];
    tensor::adam_update(params_[i], g, m_[i], v_[i], scaled, t_);
  }
}

void Adam::restore(const std::vector<std::vector<float>>& m, const std::vector<std::vector<float>>& v,
                   int64_t t) {
  TL_CHECK(m.size() == params_.size() && v.size() == params_.size(),
           "adam restore: " << m.size() << " first and " << v.size() << " second moments for "
                            << params_.size() << " parameters");
  TL_CHECK(t >= 0, "adam restore: negative step count " << t);
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const auto n = static_cast<std::size_t>(params_[i].numel());
    TL_CHECK(m[i].size() == n && v[i].size() == n,
             "adam restore: parameter " << i << " has " << n << " values, moments have " << m[i].size()
                                        << " and " << v[i].size());
  }
  // Everything is checked above, so a bad restore leaves the optimizer unchanged.
  const auto upload = [](const Tensor& dst, const std::vector<float>& src) {
    if (dst.dtype() == tensor::DType::F32) {
      dst.backend().upload(dst.slice(), src.data(), dst.bytes());
    } else {
      const std::vector<double> d(src.begin(), src.end());  // F64 moments (CPU checks)
      dst.backend().upload(dst.slice(), d.data(), dst.bytes());
    }
  };
  for (std::size_t i = 0; i < params_.size(); ++i) {
    upload(m_[i], m[i]);
    upload(v_[i], v[i]);
  }
  t_ = t;
}

void Adam::zero_grad() {
  for (Tensor& p : params_) p.zero_grad();
}

}  // namespace trafficloc::nn
