#pragma once
// Layers rebuilt from the nodes of a TF.js graph (tfjs_graph.hpp) as ordinary nn modules: the
// TF weights become named parameters in this library's layout (conv OIHW, depthwise C1HW), and
// each layer reproduces its node's arithmetic, TF 'SAME' padding included (stride 2 on an even
// size pads 0 before and 1 after, done with pad2d where conv2d's symmetric padding cannot).
#include <cstdint>
#include <memory>
#include <string>

#include "trafficloc/backbone/tfjs_graph.hpp"
#include "trafficloc/nn/module.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::backbone {

using tensor::Tensor;

struct TfHardSwish;

// Conv2D / _FusedConv2D / DepthwiseConv2dNative / FusedDepthwiseConv2dNative with its bias and
// fused Relu. Checks that the weight takes `in_channels`.
class TfConv : public nn::Module {
 public:
  TfConv(const nn::Scope& scope, const TfjsGraph& graph, const TfjsNode& node, int64_t in_channels);
  Tensor operator()(const Tensor& x) const;
  // The convolution followed by the graph's hard swish `then` (when on), computed together.
  Tensor operator()(const Tensor& x, const TfHardSwish& then) const;
  Tensor weight, bias;  // bias undefined when the node has none
  std::string tf_node;
  int64_t in_channels = 0, out_channels = 0;
  int kh = 1, kw = 1, stride = 1;
  bool depthwise = false, same = true, fused_relu = false;
};

// The activation written out after a node in the graph: none, or hard-swish
// x * c * relu6(x + 3) (c is the graph's fp16 constant for 1/6, kept exactly as TF.js uses it).
struct TfHardSwish {
  bool on = false;
  float factor = 1.f;  // 6c: applied as hard_swish(x) * 6c
  // Looks for `prefix`hard_swish/mul_1 in the graph.
  static TfHardSwish find(const TfjsGraph& graph, const std::string& prefix);
  Tensor operator()(const Tensor& x) const;
};

inline Tensor TfConv::operator()(const Tensor& x) const { return (*this)(x, TfHardSwish{}); }

// Squeeze-excite: x * gate(expand(reduce(mean_hw(x)))) with a hard-sigmoid gate
// (relu6(v + 3) * c, MobileNetV3) or a sigmoid gate (the CenterNet head).
class SqueezeExcite : public nn::Module {
 public:
  SqueezeExcite(const nn::Scope& scope, const TfjsGraph& graph, const TfjsNode& reduce_node,
                const TfjsNode& expand_node, int64_t channels, bool hard_gate, float gate_factor);
  Tensor operator()(const Tensor& x) const;
  TfConv reduce, expand;
  bool hard_gate = true;
  float gate_factor = 1.f;  // hard gate: hard_sigmoid(v) * 6c
};

// x (N,C,H,W) * s (N,C), per channel, with autograd (a 1x1 depthwise convolution).
Tensor scale_channels(const Tensor& x, const Tensor& s);

// Depthwise (no bias) then pointwise with bias: TF's separable_conv2d after batch-norm folding.
class SeparableConv : public nn::Module {
 public:
  SeparableConv(const nn::Scope& scope, const TfjsGraph& graph, const std::string& prefix,
                int64_t in_channels);
  Tensor operator()(const Tensor& x) const { return pointwise(depthwise(x)); }
  TfConv depthwise, pointwise;
  int64_t out_channels() const { return pointwise.out_channels; }
};

// MobileNetV3 expanded_conv block: [1x1 expand + act] -> depthwise + act -> [SE] -> 1x1
// project (linear) [+ input].
class InvertedResidual : public nn::Module {
 public:
  InvertedResidual(const nn::Scope& scope, const TfjsGraph& graph, const std::string& prefix,
                   int64_t in_channels);
  // `expanded`, when given, receives the expand activation (the head taps it).
  Tensor operator()(const Tensor& x, Tensor* expanded = nullptr) const;
  std::unique_ptr<TfConv> expand;  // absent in the first block
  TfHardSwish expand_act;
  std::unique_ptr<TfConv> depthwise;
  TfHardSwish depthwise_act;
  std::unique_ptr<SqueezeExcite> se;
  std::unique_ptr<TfConv> project;
  bool residual = false;
  std::string expand_output_node, output_node;  // graph names of the two results
  int64_t out_channels() const { return project->out_channels; }
  int64_t expanded_channels() const { return expand ? expand->out_channels : depthwise->in_channels; }
};

}  // namespace trafficloc::backbone
