#include "trafficloc/nn/layers.hpp"

#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::nn {

using namespace tensor;

Linear::Linear(const Scope& s, int64_t in, int64_t out, bool with_bias)
    : Linear(s, in, out, with_bias, Init::uniform(1.f / std::sqrt(float(in)))) {}

Linear::Linear(const Scope& s, int64_t in, int64_t out, bool with_bias, Init weight_init) : Module(s) {
  TL_CHECK(in > 0 && out > 0, "Linear: sizes must be positive");
  parameter(weight, "weight", {out, in}, weight_init);
  if (with_bias) parameter(bias, "bias", {out}, Init::constant(0.f));
}

Tensor Linear::operator()(const Tensor& x, Activation act) const {
  return linear(cast(x, weight.dtype()), weight, bias, act);
}

Conv2d::Conv2d(const Scope& s, int64_t in, int64_t out, int kernel, int stride_, bool with_bias)
    : Conv2d(s, in, out, kernel, stride_, with_bias, Init::uniform(std::sqrt(6.f / float(in * kernel * kernel)))) {}

Conv2d::Conv2d(const Scope& s, int64_t in, int64_t out, int kernel, int stride_, bool with_bias, Init weight_init)
    : Module(s), stride(stride_), padding(kernel / 2) {
  TL_CHECK(in > 0 && out > 0 && kernel > 0 && stride_ > 0, "Conv2d: sizes must be positive");
  parameter(weight, "weight", {out, in, kernel, kernel}, weight_init);
  if (with_bias) parameter(bias, "bias", {out}, Init::constant(0.f));
}

Tensor Conv2d::operator()(const Tensor& x) const {
  return conv2d(cast(x, weight.dtype()), weight, bias, stride, padding);
}

LayerNorm::LayerNorm(const Scope& s, int64_t dim, float e) : Module(s), eps(e) {
  parameter(gamma, "gamma", {dim}, Init::constant(1.f));
  parameter(beta, "beta", {dim}, Init::constant(0.f));
}

Tensor LayerNorm::operator()(const Tensor& x) const { return layer_norm(x, gamma, beta, eps); }

Mlp::Mlp(const Scope& s, int64_t dim, int64_t hidden)
    : Module(s), fc1(child("fc1"), dim, hidden), fc2(child("fc2"), hidden, dim) {}

Tensor Mlp::operator()(const Tensor& x) const { return fc2(fc1(x, Activation::GELU)); }

MultiHeadAttention::MultiHeadAttention(const Scope& s, int64_t dim, int h)
    : Module(s), q(child("q"), dim, dim), k(child("k"), dim, dim), v(child("v"), dim, dim),
      o(child("o"), dim, dim), heads(h) {
  TL_CHECK(h >= 1 && dim % h == 0, "MultiHeadAttention: " << dim << " channels do not split into " << h << " heads");
}

AttentionResult MultiHeadAttention::operator()(const Tensor& queries_from, const Tensor& keys_from,
                                               const std::vector<int>& logit_heads) const {
  AttentionResult r = attention(q(queries_from), k(keys_from), v(keys_from), heads, logit_heads);
  r.out = o(r.out);
  return r;
}

TransformerLayer::TransformerLayer(const Scope& s, int64_t dim, int heads, int64_t mlp_hidden,
                                   bool with_cross)
    : Module(s), cross(with_cross), norm_self(child("norm_self"), dim),
      self_attn(child("self_attn"), dim, heads),
      norm_cross(with_cross ? std::make_unique<LayerNorm>(child("norm_cross"), dim) : nullptr),
      cross_attn(with_cross ? std::make_unique<MultiHeadAttention>(child("cross_attn"), dim, heads) : nullptr),
      norm_mlp(child("norm_mlp"), dim), mlp(child("mlp"), dim, mlp_hidden) {}

Tensor TransformerLayer::operator()(const Tensor& x, const Tensor& context) const {
  TL_CHECK(!cross || context.defined(), "TransformerLayer: cross-attention needs a context");
  Tensor h = norm_self(x);
  Tensor y = add(x, self_attn(h, h).out);
  if (cross) y = add(y, (*cross_attn)((*norm_cross)(y), context).out);
  return add(y, mlp(norm_mlp(y)));
}

}  // namespace trafficloc::nn
