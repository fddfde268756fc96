#include "trafficloc/tensor/optim.hpp"

#include <cmath>

#include "kernels.hpp"
#include "trafficloc/core/error.hpp"

namespace trafficloc::tensor {

void adam_update(const Tensor& param, const Tensor& grad, const Tensor& m, const Tensor& v,
                 const AdamHyper& h, int64_t t) {
  using namespace detail;
  check_real(param, "adam");
  for (const Tensor* x : {&grad, &m, &v}) {
    check_same_backend(param, *x, "adam");
    TL_CHECK(x->shape() == param.shape() && x->dtype() == param.dtype(),
             "adam: gradient/moment shape " << to_string(x->shape()) << " differs from the parameter's "
                                            << to_string(param.shape()));
  }
  TL_CHECK(t >= 1, "adam: step numbers start at 1");
  TL_CHECK(h.lr >= 0 && h.beta1 >= 0 && h.beta1 < 1 && h.beta2 >= 0 && h.beta2 < 1 && h.eps > 0,
           "adam: bad hyper-parameters");
  AdamStep s;
  s.lr = h.lr;
  s.beta1 = h.beta1;
  s.beta2 = h.beta2;
  s.eps = h.eps;
  s.weight_decay = h.weight_decay;
  s.decoupled = h.decoupled;
  s.bias_correction1 = float(1.0 - std::pow(double(h.beta1), double(t)));
  s.bias_correction2 = float(1.0 - std::pow(double(h.beta2), double(t)));
  if (param.numel()) kernels_for(param).adam(param, grad, m, v, s);
}

}  // namespace trafficloc::tensor
