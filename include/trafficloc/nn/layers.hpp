#pragma once
// Layers with parameters: Linear, LayerNorm, an MLP, multi-head attention and a pre-norm
// transformer layer (self-attention, optional cross-attention, MLP), the building block of the
// Geometry-guided Feature Fusion. Each is a Module: parameters are named and initialised from
// their path (module.hpp).
#include <cstdint>
#include <memory>
#include <vector>

#include "trafficloc/core/backend.hpp"
#include "trafficloc/nn/module.hpp"
#include "trafficloc/tensor/attention.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::nn {

using tensor::Tensor;

class Linear : public Module {
 public:
  // Weights uniform in +-1/sqrt(in), bias zero.
  Linear(const Scope& scope, int64_t in, int64_t out, bool bias = true);
  // The same with other initial weights (e.g. zero: a new branch that starts as a no-op).
  Linear(const Scope& scope, int64_t in, int64_t out, bool bias, Init weight_init);
  // act(x W^T + b): fused into the GEMM at inference (tensor::linear).
  Tensor operator()(const Tensor& x, Activation act = Activation::None) const;
  Tensor weight, bias;
};

// 2-D convolution on NCHW tensors, square kernel; weights uniform in +-sqrt(6 / fan_in) (He
// initialisation for ReLU networks), bias zero.
class Conv2d : public Module {
 public:
  Conv2d(const Scope& scope, int64_t in, int64_t out, int kernel, int stride = 1, bool bias = true);
  // The same with other initial weights (e.g. zero: a residual branch that starts as a no-op).
  Conv2d(const Scope& scope, int64_t in, int64_t out, int kernel, int stride, bool bias, Init weight_init);
  Tensor operator()(const Tensor& x) const;  // padding kernel / 2 ("same" for odd kernels)
  Tensor weight, bias;
  int stride = 1, padding = 0;
};

class LayerNorm : public Module {
 public:
  LayerNorm(const Scope& scope, int64_t dim, float eps = 1e-5f);
  Tensor operator()(const Tensor& x) const;
  Tensor gamma, beta;
  float eps = 1e-5f;
};

// Linear -> GELU -> Linear
class Mlp : public Module {
 public:
  Mlp(const Scope& scope, int64_t dim, int64_t hidden);
  Tensor operator()(const Tensor& x) const;
  Linear fc1, fc2;
};

class MultiHeadAttention : public Module {
 public:
  MultiHeadAttention(const Scope& scope, int64_t dim, int heads);
  // queries_from (B, Lq, dim), keys_from (B, Lk, dim) -> out (B, Lq, dim) and the raw logits
  // of the chosen heads (see tensor::attention).
  tensor::AttentionResult operator()(const Tensor& queries_from, const Tensor& keys_from,
                                     const std::vector<int>& logit_heads = {}) const;
  Linear q, k, v, o;
  int heads = 1;
};

// x += SelfAttn(LN(x)); if context: x += CrossAttn(LN(x), context); x += Mlp(LN(x)).
class TransformerLayer : public Module {
 public:
  TransformerLayer(const Scope& scope, int64_t dim, int heads, int64_t mlp_hidden, bool cross);
  Tensor operator()(const Tensor& x, const Tensor& context = {}) const;
  bool cross = false;
  LayerNorm norm_self;
  MultiHeadAttention self_attn;
  std::unique_ptr<LayerNorm> norm_cross;  // only with cross-attention
  std::unique_ptr<MultiHeadAttention> cross_attn;
  LayerNorm norm_mlp;
  Mlp mlp;
};

}  // namespace trafficloc::nn
