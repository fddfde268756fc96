#include "trafficloc/nn/layers.hpp"

#include <cmath>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::nn {

using namespace tensor;

namespace {
Tensor uniform(Backend& be, Shape shape, float bound, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-bound, bound);
  std::vector<float> v(static_cast<std::size_t>(numel_of(shape)));
  for (float& x : v) x = u(rng);
  Tensor t = Tensor::from_host(be, std::move(shape), std::span<const float>(v));
  t.requires_grad_();
  return t;
}
Tensor constant(Backend& be, Shape shape, double value) {
  Tensor t = Tensor::full(be, std::move(shape), value);
  t.requires_grad_();
  return t;
}
void append(std::vector<Tensor>& out, const std::vector<Tensor>& more) {
  out.insert(out.end(), more.begin(), more.end());
}
}  // namespace

Linear::Linear(Backend& be, int64_t in, int64_t out, uint32_t seed, bool with_bias) {
  TL_CHECK(in > 0 && out > 0, "Linear: sizes must be positive");
  weight = uniform(be, {out, in}, 1.f / std::sqrt(float(in)), seed);
  if (with_bias) bias = constant(be, {out}, 0.0);
}

Tensor Linear::operator()(const Tensor& x) const { return linear(x, weight, bias); }

std::vector<Tensor> Linear::parameters() const {
  if (bias.defined()) return {weight, bias};
  return {weight};
}

LayerNorm::LayerNorm(Backend& be, int64_t dim, float e) : eps(e) {
  gamma = constant(be, {dim}, 1.0);
  beta = constant(be, {dim}, 0.0);
}

Tensor LayerNorm::operator()(const Tensor& x) const { return layer_norm(x, gamma, beta, eps); }

Mlp::Mlp(Backend& be, int64_t dim, int64_t hidden, uint32_t seed)
    : fc1(be, dim, hidden, seed), fc2(be, hidden, dim, seed + 1) {}

Tensor Mlp::operator()(const Tensor& x) const { return fc2(gelu(fc1(x))); }

std::vector<Tensor> Mlp::parameters() const {
  std::vector<Tensor> p = fc1.parameters();
  append(p, fc2.parameters());
  return p;
}

MultiHeadAttention::MultiHeadAttention(Backend& be, int64_t dim, int h, uint32_t seed)
    : q(be, dim, dim, seed), k(be, dim, dim, seed + 1), v(be, dim, dim, seed + 2),
      o(be, dim, dim, seed + 3), heads(h) {
  TL_CHECK(h >= 1 && dim % h == 0, "MultiHeadAttention: " << dim << " channels do not split into " << h << " heads");
}

AttentionResult MultiHeadAttention::operator()(const Tensor& queries_from, const Tensor& keys_from,
                                               const std::vector<int>& logit_heads) const {
  AttentionResult r = attention(q(queries_from), k(keys_from), v(keys_from), heads, logit_heads);
  r.out = o(r.out);
  return r;
}

std::vector<Tensor> MultiHeadAttention::parameters() const {
  std::vector<Tensor> p;
  for (const Linear* l : {&q, &k, &v, &o}) append(p, l->parameters());
  return p;
}

TransformerLayer::TransformerLayer(Backend& be, int64_t dim, int heads, int64_t mlp_hidden,
                                   bool with_cross, uint32_t seed)
    : norm_self(be, dim), norm_cross(be, dim), norm_mlp(be, dim),
      self_attn(be, dim, heads, seed), cross_attn(be, dim, heads, seed + 10),
      mlp(be, dim, mlp_hidden, seed + 20), cross(with_cross) {}

Tensor TransformerLayer::operator()(const Tensor& x, const Tensor& context) const {
  TL_CHECK(!cross || context.defined(), "TransformerLayer: cross-attention needs a context");
  Tensor h = norm_self(x);
  Tensor y = add(x, self_attn(h, h).out);
  if (cross) y = add(y, cross_attn(norm_cross(y), context).out);
  return add(y, mlp(norm_mlp(y)));
}

std::vector<Tensor> TransformerLayer::parameters() const {
  std::vector<Tensor> p = norm_self.parameters();
  append(p, self_attn.parameters());
  if (cross) {
    append(p, norm_cross.parameters());
    append(p, cross_attn.parameters());
  }
  append(p, norm_mlp.parameters());
  append(p, mlp.parameters());
  return p;
}

}  // namespace trafficloc::nn
