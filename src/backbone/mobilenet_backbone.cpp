#include "trafficloc/backbone/mobilenet_backbone.hpp"

#include <filesystem>

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::backbone {

using namespace tensor;

namespace {
const std::string kTrunk = "tower_0/MobilenetV3/";
const std::string kHead = "tower_0/CenternetHead/";

std::string block_prefix(int i) {
  return kTrunk + (i == 0 ? std::string("expanded_conv/") : "expanded_conv_" + std::to_string(i) + "/");
}

// The first input of the one `op` node under `prefix` must be `want` (a wiring check).
void expect_input(const TfjsGraph& g, const std::string& prefix, const std::string& op, const std::string& want) {
  const TfjsNode& n = g.unique_node(prefix, op);
  TL_CHECK(!n.inputs.empty() && n.inputs[0] == want,
           g.source() << ": '" << n.name << "' reads '" << (n.inputs.empty() ? "" : n.inputs[0]) << "', expected '" << want << "'");
}
}  // namespace

HeadLateral::HeadLateral(const nn::Scope& s, const TfjsGraph& g, const std::string& prefix, int64_t in_channels)
    : Module(s), reduce(child("reduce"), g, g.unique_node(prefix + "1x1/", "_FusedConv2D"), in_channels),
      conv(child("conv"), g, prefix + "3x3/", reduce.out_channels),
      input_node(g.unique_node(prefix + "1x1/", "_FusedConv2D").inputs.at(0)) {}

HeadUpsample::HeadUpsample(const nn::Scope& s, const TfjsGraph& g, const std::string& prefix, int64_t in_channels)
    : Module(s), x(child("x"), g, prefix + "branch_x_upsample_resize/", in_channels),
      y(child("y"), g, prefix + "branch_y_upsample_resize/", in_channels) {
  TL_CHECK(x.out_channels() == y.out_channels(), g.source() << ": the branches of '" << prefix << "' differ in width");
  const TfjsNode& r = g.unique_node(prefix, "ResizeBilinear");
  TL_CHECK(!r.attribute("align_corners").b && !r.attribute("half_pixel_centers").b,
           g.source() << ": '" << r.name << "' is not TF's legacy resize (align_corners, half_pixel_centers false)");
}

Tensor HeadUpsample::operator()(const Tensor& in) const {
  // The graph's output size is a constant folded for 512 x 512 inputs; it is twice the input.
  return upsample_bilinear2x_asymmetric(add(x(in), y(in)));
}

CenternetHead::CenternetHead(const nn::Scope& s, const TfjsGraph& g, int64_t in4, int64_t in8, int64_t in16,
                             int64_t in32)
    : Module(s), lateral16(child("lateral16"), g, kHead + "c4_reverse/", in16),
      lateral8(child("lateral8"), g, kHead + "c3_reverse/", in8),
      lateral4(child("lateral4"), g, kHead + "c2_reverse/", in4) {
  up32 = std::make_unique<HeadUpsample>(child("up32"), g, kHead + "c5_upsample/", in32);
  up16 = std::make_unique<HeadUpsample>(child("up16"), g, kHead + "c4_upsample/",
                                        lateral16.conv.out_channels() + up32->x.out_channels());
  up8 = std::make_unique<HeadUpsample>(child("up8"), g, kHead + "c3_upsample/",
                                       lateral8.conv.out_channels() + up16->x.out_channels());
  out_channels = lateral4.conv.out_channels() + up8->x.out_channels();
  se = std::make_unique<SqueezeExcite>(child("se"), g, g.node(kHead + "conv1x1_se_a/Relu"),
                                       g.node(kHead + "conv1x1_se_b/Conv2D"), out_channels, false, 1.f);
  // The wiring this forward assumes.
  expect_input(g, kHead + "c4_upsample/branch_x_upsample_resize/", "DepthwiseConv2dNative", kHead + "Relu");
  expect_input(g, kHead + "c3_upsample/branch_x_upsample_resize/", "DepthwiseConv2dNative", kHead + "Relu_1");
  expect_input(g, kHead, "Mean", kHead + "Relu_2");
  for (const auto& [concat, lateral] : {std::pair{"concat", "c4_reverse"}, {"concat_1", "c3_reverse"}, {"concat_2", "c2_reverse"}}) {
    const TfjsNode& c = g.node(kHead + concat);
    TL_CHECK(c.inputs.size() >= 2 && c.inputs[0] == kHead + lateral + "/3x3/BatchNorm/FusedBatchNorm",
             g.source() << ": '" << c.name << "' does not put the lateral branch first");
  }
}

Tensor CenternetHead::operator()(const Tensor& tap4, const Tensor& tap8, const Tensor& tap16, const Tensor& x32) const {
  Tensor h = relu(concat_channels({lateral16(tap16), (*up32)(x32)}));
  h = relu(concat_channels({lateral8(tap8), (*up16)(h)}));
  h = relu(concat_channels({lateral4(tap4), (*up8)(h)}));
  return (*se)(h);
}

MobileNetV3Backbone::MobileNetV3Backbone(const nn::Scope& s, const std::string& model_dir) : Module(s) {
  const std::string json = (std::filesystem::path(model_dir) / "centernet.json").string();
  const TfjsGraph g = TfjsGraph::load(json);
  TL_CHECK(g.find_node("tower_0/images"), json << ": no input node 'tower_0/images' (not the CenterNet model?)");

  stem = std::make_unique<TfConv>(child("stem"), g, g.unique_node(kTrunk + "Conv/", "_FusedConv2D"), 3);
  expect_input(g, kTrunk + "Conv/", "_FusedConv2D", "tower_0/images");
  stem_act = TfHardSwish::find(g, kTrunk + "Conv/");
  std::string prev = stem_act.on ? kTrunk + "Conv/hard_swish/mul_1" : stem->tf_node;
  int64_t ch = stem->out_channels;
  int stride = stem->stride;
  for (int i = 0; g.find_node(block_prefix(i) + "depthwise/depthwise"); ++i) {
    auto b = std::make_unique<InvertedResidual>(child("blocks." + std::to_string(i)), g, block_prefix(i), ch);
    const TfjsNode& first = b->expand ? g.node(b->expand->tf_node) : g.node(b->depthwise->tf_node);
    TL_CHECK(first.inputs.at(0) == prev, json << ": block '" << block_prefix(i) << "' does not read '" << prev << "'");
    prev = b->output_node;
    ch = b->out_channels();
    stride *= b->depthwise->stride;
    if (stride == 8) out8_ = i;
    if (stride == 16) out16_ = i;
    blocks.push_back(std::move(b));
  }
  TL_CHECK(stride == 32 && out8_ >= 0 && out16_ >= 0, json << ": the trunk does not reach strides 8, 16 and 32");
  last = std::make_unique<TfConv>(child("last"), g, g.unique_node("tower_0/extern1/", "_FusedConv2D"), ch);
  expect_input(g, "tower_0/extern1/", "_FusedConv2D", prev);
  last_act = TfHardSwish::find(g, "tower_0/extern1/");

  // The head's taps: find which block produced what each lateral branch reads.
  const auto tap = [&](const std::string& lateral, bool expanded) {
    const std::string in = g.unique_node(kHead + lateral + "/1x1/", "_FusedConv2D").inputs.at(0);
    for (std::size_t i = 0; i < blocks.size(); ++i)
      if ((expanded ? blocks[i]->expand_output_node : blocks[i]->output_node) == in) return int(i);
    throw Error(json + ": the head's '" + lateral + "' reads '" + in + "', not a tap this import knows");
  };
  tap4_ = tap("c2_reverse", true);
  tap8_ = tap("c3_reverse", true);
  TL_CHECK(tap("c4_reverse", false) == out16_, json << ": the 1/16 lateral does not read the last 1/16 block");
  expect_input(g, kHead + "c5_upsample/branch_x_upsample_resize/", "DepthwiseConv2dNative",
               last_act.on ? "tower_0/extern1/hard_swish/mul_1" : last->tf_node);
  head = std::make_unique<CenternetHead>(child("head"), g, blocks[tap4_]->expanded_channels(),
                                         blocks[tap8_]->expanded_channels(), blocks[out16_]->out_channels(),
                                         last->out_channels);
  channels4 = head->out_channels;
  channels8 = blocks[out8_]->out_channels();
  channels16 = blocks[out16_]->out_channels();
  channels32 = last->out_channels;
}

MobileNetV3Backbone::~MobileNetV3Backbone() = default;

BackboneFeatures MobileNetV3Backbone::forward(const Tensor& image) const {
  TL_CHECK(image.rank() == 4 && image.dim(1) == 3 && image.dim(2) % 32 == 0 && image.dim(3) % 32 == 0 && image.dim(2) > 0 &&
               image.dim(3) > 0,
           "MobileNetV3Backbone: the image must be (N, 3, H, W) with H and W multiples of 32, got "
               << to_string(image.shape()));
  BackboneFeatures f;
  Tensor x = (*stem)(image, stem_act);
  Tensor tap4, tap8;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    Tensor expanded;
    x = (*blocks[i])(x, &expanded);
    if (int(i) == tap4_) tap4 = expanded;
    if (int(i) == tap8_) tap8 = expanded;
    if (int(i) == out8_) f.stride8 = x;
    if (int(i) == out16_) f.stride16 = x;
  }
  f.stride32 = (*last)(x, last_act);
  f.stride4 = (*head)(tap4, tap8, f.stride16, f.stride32);
  return f;
}

}  // namespace trafficloc::backbone
