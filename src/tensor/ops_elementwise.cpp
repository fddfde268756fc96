#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/elementwise.hpp"
#include "trafficloc/tensor/reduce.hpp"

namespace trafficloc::tensor {

using namespace detail;

namespace {

Tensor unary_op(UnaryOp op, float alpha, const Tensor& x, const char* name) {
  check_real(x, name);
  Tensor y = empty_like(x);
  if (x.numel()) kernels_for(x).unary(op, alpha, x, y);
  if (should_record({&x})) {
    record(name, {x}, {&y}, [x, op, alpha](const std::vector<Tensor>& g) {
      Tensor gx = empty_like(x);
      if (x.numel()) kernels_for(x).unary_backward(op, alpha, x, g[0], gx);
      return std::vector<Tensor>{gx};
    });
  }
  return y;
}

// b broadcasts over the leading dimensions of a: its shape is a suffix of a's.
void check_broadcast(const Tensor& a, const Tensor& b, const char* name) {
  check_real(a, name);
  check_real(b, name);
  check_same_backend(a, b, name);
  TL_CHECK(a.dtype() == b.dtype(), name << ": mixed dtypes");
  bool ok = b.rank() <= a.rank();
  for (int i = 1; ok && i <= b.rank(); ++i) ok = a.shape()[a.rank() - i] == b.shape()[b.rank() - i];
  TL_CHECK(ok, name << ": shape " << to_string(b.shape()) << " does not broadcast onto "
                    << to_string(a.shape()) << " (it must match a trailing part)");
}

// Sums a gradient of a's shape down to b's shape (the broadcast dimensions).
Tensor reduce_to(const Tensor& g, const Tensor& b) {
  if (g.numel() == b.numel()) return g.view(b.shape());
  if (b.numel() == 0) return Tensor::zeros(g.backend(), b.shape(), g.dtype());
  return sum(g.view({g.numel() / b.numel(), b.numel()}), 0).view(b.shape());
}

Tensor binary_raw(BinaryOp op, const Tensor& a, const Tensor& b) {
  Tensor y = empty_like(a);
  if (a.numel()) kernels_for(a).binary(op, a, b, y);
  return y;
}

Tensor binary_op(BinaryOp op, const Tensor& a, const Tensor& b, const char* name) {
  check_broadcast(a, b, name);
  Tensor y = binary_raw(op, a, b);
  if (should_record({&a, &b})) {
    // div's backward needs its output; the others keep nothing beyond their inputs.
    const Tensor y_saved = op == BinaryOp::Div ? y.detach() : Tensor();
    record(name, {a, b}, {&y}, [a, b, op, y_saved](const std::vector<Tensor>& g) {
      Tensor ga, gb;
      if (op == BinaryOp::Div) {
        // d(a/b)/da = 1/b, d(a/b)/db = -a/b^2 = -(1/b) * y
        const Tensor g_over_b = binary_raw(BinaryOp::Div, g[0], b);
        if (a.requires_grad()) ga = g_over_b;
        if (b.requires_grad()) gb = scale(reduce_to(binary_raw(BinaryOp::Mul, g_over_b, y_saved), b), -1.f);
      } else if (op == BinaryOp::Mul) {
        if (a.requires_grad()) ga = binary_raw(BinaryOp::Mul, g[0], b);
        if (b.requires_grad()) gb = reduce_to(binary_raw(BinaryOp::Mul, g[0], a), b);
      } else {
        if (a.requires_grad()) ga = g[0];
        if (b.requires_grad()) {
          gb = reduce_to(g[0], b);
          if (op == BinaryOp::Sub) gb = scale(gb, -1.f);
        }
      }
      return std::vector<Tensor>{ga, gb};
    });
  }
  return y;
}

}  // namespace

Tensor add(const Tensor& a, const Tensor& b) { return binary_op(BinaryOp::Add, a, b, "add"); }
Tensor sub(const Tensor& a, const Tensor& b) { return binary_op(BinaryOp::Sub, a, b, "sub"); }
Tensor mul(const Tensor& a, const Tensor& b) { return binary_op(BinaryOp::Mul, a, b, "mul"); }
Tensor div(const Tensor& a, const Tensor& b) { return binary_op(BinaryOp::Div, a, b, "div"); }
Tensor scale(const Tensor& x, float f) { return unary_op(UnaryOp::Scale, f, x, "scale"); }
Tensor relu(const Tensor& x) { return unary_op(UnaryOp::ReLU, 0.f, x, "relu"); }
Tensor leaky_relu(const Tensor& x, float s) { return unary_op(UnaryOp::LeakyReLU, s, x, "leaky_relu"); }
Tensor gelu(const Tensor& x) { return unary_op(UnaryOp::GELU, 0.f, x, "gelu"); }
Tensor sigmoid(const Tensor& x) { return unary_op(UnaryOp::Sigmoid, 0.f, x, "sigmoid"); }
Tensor hard_swish(const Tensor& x) { return unary_op(UnaryOp::HardSwish, 0.f, x, "hard_swish"); }
Tensor hard_sigmoid(const Tensor& x) { return unary_op(UnaryOp::HardSigmoid, 0.f, x, "hard_sigmoid"); }
Tensor exp(const Tensor& x) { return unary_op(UnaryOp::Exp, 0.f, x, "exp"); }
Tensor log(const Tensor& x) { return unary_op(UnaryOp::Log, 0.f, x, "log"); }

namespace detail {

Tensor activation_op(const Tensor& y, Activation act, float act_scale) {
  Tensor a;
  switch (act) {
    case Activation::None: return y;
    case Activation::ReLU: a = relu(y); break;
    case Activation::GELU: a = gelu(y); break;
    case Activation::HardSwish: a = hard_swish(y); break;
  }
  TL_CHECK(a.defined(), "unknown activation " << int(act));
  return act_scale == 1.f ? a : scale(a, act_scale);
}

}  // namespace detail

Tensor cast(const Tensor& x, DType dtype) {
  check_real(x, "cast");
  TL_CHECK(dtype != DType::I32, "cast: wants a real dtype (f32, f64 or f16), not i32");
  if (x.dtype() == dtype) return x;
  Tensor y = empty_like(x, x.shape(), dtype);
  if (x.numel()) kernels_for(x).convert(x, y);
  if (should_record({&x})) {
    const DType from = x.dtype();
    record("cast", {x}, {&y}, [from](const std::vector<Tensor>& g) { return std::vector<Tensor>{cast(g[0], from)}; });
  }
  return y;
}

}  // namespace trafficloc::tensor
