#pragma once
// Layers with parameters: Linear, LayerNorm, an MLP, multi-head attention and a pre-norm
// transformer layer (self-attention, optional cross-attention, MLP), the building block of the
// Geometry-guided Feature Fusion. Initialisation is seeded.
#include <cstdint>
#include <vector>

#include "trafficloc/core/backend.hpp"
#include "trafficloc/tensor/attention.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::nn {

using tensor::Tensor;

class Linear {
 public:
  Linear() = default;
  // Weights uniform in +-1/sqrt(in), bias zero.
  Linear(Backend& backend, int64_t in, int64_t out, uint32_t seed, bool bias = true);
  Tensor operator()(const Tensor& x) const;
  std::vector<Tensor> parameters() const;
  Tensor weight, bias;
};

class LayerNorm {
 public:
  LayerNorm() = default;
  LayerNorm(Backend& backend, int64_t dim, float eps = 1e-5f);
  Tensor operator()(const Tensor& x) const;
  std::vector<Tensor> parameters() const { return {gamma, beta}; }
  Tensor gamma, beta;
  float eps = 1e-5f;
};

// Linear -> GELU -> Linear
class Mlp {
 public:
  Mlp() = default;
  Mlp(Backend& backend, int64_t dim, int64_t hidden, uint32_t seed);
  Tensor operator()(const Tensor& x) const;
  std::vector<Tensor> parameters() const;
  Linear fc1, fc2;
};

class MultiHeadAttention {
 public:
  MultiHeadAttention() = default;
  MultiHeadAttention(Backend& backend, int64_t dim, int heads, uint32_t seed);
  // queries_from (B, Lq, dim), keys_from (B, Lk, dim) -> out (B, Lq, dim) and the raw logits
  // of the chosen heads (see tensor::attention).
  tensor::AttentionResult operator()(const Tensor& queries_from, const Tensor& keys_from,
                                     const std::vector<int>& logit_heads = {}) const;
  std::vector<Tensor> parameters() const;
  Linear q, k, v, o;
  int heads = 1;
};

// x += SelfAttn(LN(x)); if context: x += CrossAttn(LN(x), context); x += Mlp(LN(x)).
class TransformerLayer {
 public:
  TransformerLayer() = default;
  TransformerLayer(Backend& backend, int64_t dim, int heads, int64_t mlp_hidden, bool cross,
                   uint32_t seed);
  Tensor operator()(const Tensor& x, const Tensor& context = {}) const;
  std::vector<Tensor> parameters() const;
  LayerNorm norm_self, norm_cross, norm_mlp;
  MultiHeadAttention self_attn, cross_attn;
  Mlp mlp;
  bool cross = false;
};

}  // namespace trafficloc::nn
