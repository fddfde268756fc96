#include "trafficloc/backbone/tf_layers.hpp"

#include <algorithm>
#include <cmath>

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::backbone {

using namespace tensor;

namespace {

// The scalar constant among a node's inputs (e.g. the 1/6 of hard-swish, the 3 of relu6(x + 3)).
float scalar_input(const TfjsGraph& graph, const TfjsNode& node) {
  for (const std::string& in : node.inputs)
    if (const TfjsWeight* w = graph.find_weight(in); w && w->numel() == 1 && !w->values.empty()) return w->values[0];
  throw Error(graph.source() + ": node '" + node.name + "' has no scalar constant input");
}

void check_add3(const TfjsGraph& graph, const std::string& name) {
  const float three = scalar_input(graph, graph.node(name));
  TL_CHECK(three == 3.f, graph.source() << ": node '" << name << "' adds " << three << ", not 3 (not hard-swish)");
}

// TF 'SAME': out = ceil(n / s), the padding split with the extra one after.
void same_padding(int64_t n, int k, int s, int64_t& before, int64_t& after) {
  const int64_t out = (n + s - 1) / s;
  const int64_t total = std::max<int64_t>((out - 1) * s + k - n, 0);
  before = total / 2;
  after = total - before;
}

}  // namespace

TfConv::TfConv(const nn::Scope& s, const TfjsGraph& graph, const TfjsNode& node, int64_t in_ch)
    : Module(s), tf_node(node.name), in_channels(in_ch) {
  const std::string& src = graph.source();
  TL_CHECK(node.op == "Conv2D" || node.op == "_FusedConv2D" || node.op == "DepthwiseConv2dNative" ||
               node.op == "FusedDepthwiseConv2dNative",
           src << ": node '" << node.name << "' is a " << node.op << ", not a convolution");
  depthwise = node.op.find("Depthwise") != std::string::npos;
  TL_CHECK(node.inputs.size() >= 2, src << ": node '" << node.name << "' has no weight input");
  if (const TfjsAttr* f = node.find_attr("data_format"))
    TL_CHECK(f->s.empty() || f->s == "NHWC", src << ": node '" << node.name << "' is " << f->s << ", not NHWC");
  const std::string pad = node.attribute("padding").s;
  TL_CHECK(pad == "SAME" || pad == "VALID", src << ": node '" << node.name << "' has padding " << pad);
  same = pad == "SAME";
  const std::vector<int64_t>& st = node.attribute("strides").ints;
  TL_CHECK(st.size() == 4 && st[1] == st[2] && st[1] >= 1, src << ": node '" << node.name << "' has unsupported strides");
  stride = int(st[1]);
  if (const TfjsAttr* d = node.find_attr("dilations"))
    for (int64_t v : d->ints) TL_CHECK(v == 1, src << ": node '" << node.name << "' is dilated");
  int64_t args = 0;
  if (const TfjsAttr* f = node.find_attr("fused_ops")) {
    for (const std::string& op : f->strings) {
      if (op == "BiasAdd") args = 1;
      else if (op == "Relu") fused_relu = true;
      else throw Error(src + ": node '" + node.name + "' fuses unsupported op " + op);
    }
  }

  const TfjsWeight& w = graph.weight(node.inputs[1]);
  TL_CHECK(w.shape.size() == 4 && !w.values.empty(), src << ": weight '" << w.name << "' is not a 4-d float kernel");
  kh = int(w.shape[0]);
  kw = int(w.shape[1]);
  const int64_t cin = w.shape[2], cm = w.shape[3];
  if (depthwise) {
    TL_CHECK(cm == 1, src << ": weight '" << w.name << "' has channel multiplier " << cm << " (only 1 is supported)");
    out_channels = cin;
  } else {
    out_channels = cm;
  }
  TL_CHECK(cin == in_channels, src << ": node '" << node.name << "' takes " << cin << " channels, the layer before gives "
                                   << in_channels);
  // TF HWIO -> OIHW; depthwise HWC1 -> C1HW.
  std::vector<float> v(w.values.size());
  for (int y = 0; y < kh; ++y)
    for (int x = 0; x < kw; ++x)
      for (int64_t i = 0; i < cin; ++i)
        for (int64_t o = 0; o < cm; ++o) {
          const float val = w.values[std::size_t(((int64_t(y) * kw + x) * cin + i) * cm + o)];
          const int64_t oc = depthwise ? i : o, ic = depthwise ? 0 : i;
          v[std::size_t(((oc * (depthwise ? 1 : cin) + ic) * kh + y) * kw + x)] = val;
        }
  const Shape shape = depthwise ? Shape{cin, 1, kh, kw} : Shape{cm, cin, kh, kw};
  parameter(weight, "weight", shape, nn::Init::constant(0.f));
  weight = Tensor::from_host(backend(), shape, std::span<const float>(v)).requires_grad_();

  if (args) {
    TL_CHECK(node.inputs.size() >= 3, src << ": node '" << node.name << "' has no bias input");
    const TfjsWeight& b = graph.weight(node.inputs[2]);
    TL_CHECK(b.numel() == out_channels && !b.values.empty(),
             src << ": bias '" << b.name << "' has " << b.numel() << " values for " << out_channels << " channels");
    parameter(bias, "bias", {out_channels}, nn::Init::constant(0.f));
    bias = Tensor::from_host(backend(), {out_channels}, std::span<const float>(b.values)).requires_grad_();
  }
}

Tensor TfConv::operator()(const Tensor& x, const TfHardSwish& then) const {
  TL_CHECK(x.rank() == 4 && x.dim(1) == in_channels,
           "layer '" << path() << "': expected (N, " << in_channels << ", H, W), got " << to_string(x.shape()));
  Tensor in = x;
  ConvPadding pad;
  if (same) {
    int64_t t, b, l, r;
    same_padding(x.dim(2), kh, stride, t, b);
    same_padding(x.dim(3), kw, stride, l, r);
    // The convolution pads min(t, l) on every side and TF's extra rows and columns after the
    // input by itself; only padding before the input beyond that needs a padded copy.
    const int64_t before = std::min(t, l);
    pad = ConvPadding(int(before), int(b - before), int(r - before));
    if (t != before || l != before || b < before || r < before) {
      const int64_t p = std::min({t, b, l, r});
      in = pad2d(x, int(t - p), int(b - p), int(l - p), int(r - p));
      pad = ConvPadding(int(p));
    }
  }
  // The fused Relu, or else the hard swish that follows in the graph, runs inside the
  // convolution (its epilogue) instead of as a pass of its own over the output.
  Activation act = fused_relu ? Activation::ReLU : Activation::None;
  float act_scale = 1.f;
  if (then.on && !fused_relu) {
    act = Activation::HardSwish;
    act_scale = then.factor;
  }
  Tensor y = depthwise ? depthwise_conv2d(in, weight, bias, stride, pad, act, act_scale)
                       : conv2d(in, weight, bias, stride, pad, act, act_scale);
  return then.on && fused_relu ? then(y) : y;
}

TfHardSwish TfHardSwish::find(const TfjsGraph& graph, const std::string& prefix) {
  TfHardSwish h;
  if (!graph.find_node(prefix + "hard_swish/mul_1")) return h;
  check_add3(graph, prefix + "hard_swish/add");
  h.on = true;
  h.factor = 6.f * scalar_input(graph, graph.node(prefix + "hard_swish/mul"));
  return h;
}

Tensor TfHardSwish::operator()(const Tensor& x) const {
  if (!on) return x;
  Tensor y = hard_swish(x);
  return factor == 1.f ? y : scale(y, factor);
}

Tensor scale_channels(const Tensor& x, const Tensor& s) {
  TL_CHECK(x.rank() == 4 && s.rank() == 2 && s.dim(0) == x.dim(0) && s.dim(1) == x.dim(1),
           "scale_channels: " << to_string(s.shape()) << " does not scale " << to_string(x.shape()));
  const int64_t N = x.dim(0), C = x.dim(1), H = x.dim(2), W = x.dim(3);
  // Batch folded into channels: one depthwise 1x1 whose taps are the scales.
  Tensor y = depthwise_conv2d(reshape(x, {1, N * C, H, W}), reshape(s, {N * C, 1, 1, 1}), Tensor(), 1, 0);
  return reshape(y, {N, C, H, W});
}

SqueezeExcite::SqueezeExcite(const nn::Scope& s, const TfjsGraph& graph, const TfjsNode& reduce_node,
                             const TfjsNode& expand_node, int64_t channels, bool hard, float factor)
    : Module(s), reduce(child("reduce"), graph, reduce_node, channels),
      expand(child("expand"), graph, expand_node, reduce.out_channels), hard_gate(hard), gate_factor(factor) {
  TL_CHECK(expand.out_channels == channels, graph.source() << ": squeeze-excite '" << expand_node.name << "' gives "
                                                           << expand.out_channels << " channels for " << channels);
}

Tensor SqueezeExcite::operator()(const Tensor& x) const {
  const int64_t N = x.dim(0), C = x.dim(1);
  Tensor v = reshape(global_avg_pool(x), {N, C, 1, 1});
  v = expand(reduce(v));
  Tensor g = hard_gate ? hard_sigmoid(v) : sigmoid(v);
  if (hard_gate && gate_factor != 1.f) g = scale(g, gate_factor);
  return scale_channels(x, reshape(g, {N, C}));
}

SeparableConv::SeparableConv(const nn::Scope& s, const TfjsGraph& graph, const std::string& prefix,
                             int64_t in_channels)
    : Module(s), depthwise(child("depthwise"), graph, graph.unique_node(prefix, "DepthwiseConv2dNative"), in_channels),
      pointwise(child("pointwise"), graph, graph.unique_node(prefix, "_FusedConv2D"), in_channels) {}

InvertedResidual::InvertedResidual(const nn::Scope& s, const TfjsGraph& graph, const std::string& prefix,
                                   int64_t in_channels)
    : Module(s) {
  int64_t ch = in_channels;
  if (graph.find_node(prefix + "expand/Relu") || graph.find_node(prefix + "expand/BatchNorm/FusedBatchNorm")) {
    expand = std::make_unique<TfConv>(child("expand"), graph, graph.unique_node(prefix + "expand/", "_FusedConv2D"), ch);
    expand_act = TfHardSwish::find(graph, prefix + "expand/");
    ch = expand->out_channels;
    expand_output_node = expand_act.on ? prefix + "expand/hard_swish/mul_1" : expand->tf_node;
  }
  depthwise = std::make_unique<TfConv>(child("depthwise"), graph,
                                       graph.unique_node(prefix + "depthwise/", "FusedDepthwiseConv2dNative"), ch);
  depthwise_act = TfHardSwish::find(graph, prefix + "depthwise/");
  if (graph.find_node(prefix + "squeeze_excite/Mean")) {
    check_add3(graph, prefix + "squeeze_excite/Conv_1/add");
    se = std::make_unique<SqueezeExcite>(child("se"), graph, graph.unique_node(prefix + "squeeze_excite/Conv/", "_FusedConv2D"),
                                         graph.unique_node(prefix + "squeeze_excite/Conv_1/", "_FusedConv2D"), ch, true,
                                         6.f * scalar_input(graph, graph.node(prefix + "squeeze_excite/Conv_1/mul")));
  }
  project = std::make_unique<TfConv>(child("project"), graph, graph.unique_node(prefix + "project/", "_FusedConv2D"), ch);
  TL_CHECK(!project->fused_relu, graph.source() << ": '" << project->tf_node << "' is not a linear projection");
  residual = graph.find_node(prefix + "add") != nullptr;
  TL_CHECK(!residual || (in_channels == project->out_channels && depthwise->stride == 1),
           graph.source() << ": residual '" << prefix << "add' joins different shapes");
  output_node = residual ? prefix + "add" : project->tf_node;
}

Tensor InvertedResidual::operator()(const Tensor& x, Tensor* expanded) const {
  Tensor h = expand ? (*expand)(x, expand_act) : x;
  if (expanded) *expanded = h;
  h = (*depthwise)(h, depthwise_act);
  if (se) h = (*se)(h);
  h = (*project)(h);
  return residual ? add(h, x) : h;
}

}  // namespace trafficloc::backbone
