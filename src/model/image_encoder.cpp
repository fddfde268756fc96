#include "trafficloc/model/image_encoder.hpp"

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::model {

using namespace tensor;

ResidualBlock::ResidualBlock(const nn::Scope& s, int64_t c)
    : Module(s), conv1(child("conv1"), c, c, 3), conv2(child("conv2"), c, c, 3) {}

Tensor ResidualBlock::operator()(const Tensor& x) const { return relu(add(x, conv2(relu(conv1(x))))); }

EncoderStage::EncoderStage(const nn::Scope& s, int64_t in, int64_t out)
    : Module(s), down(child("down"), in, out, 3, 2), block(child("block"), out) {}

Tensor EncoderStage::operator()(const Tensor& x) const { return block(relu(down(x))); }

namespace {
// Number of upsampling steps from the 1/16 map down to the fine stride.
int fine_levels(const ModelConfig& c) { return c.fine_stride == 2 ? 3 : 2; }
}  // namespace

ImageEncoder::ImageEncoder(const nn::Scope& s, const ModelConfig& c)
    : Module(s), config(c),
      to_tokens(child("to_tokens"), c.encoder_channels[3], c.dim),
      fine_head(child("fine_head"), c.encoder_channels[3 - fine_levels(c)], c.fine_channels, 3) {
  int in = 3;
  for (int i = 0; i < 4; ++i) {
    stages.push_back(std::make_unique<EncoderStage>(child("stages." + std::to_string(i)), in, c.encoder_channels[i]));
    in = c.encoder_channels[i];
  }
  // Level l goes from stride 16 / 2^l to 16 / 2^(l+1): reduce the coarse map to the skip's
  // channels, upsample, add the skip's lateral 1x1 conv.
  for (int l = 0; l < fine_levels(c); ++l) {
    const int from = c.encoder_channels[3 - l], to = c.encoder_channels[2 - l];
    reduce.push_back(std::make_unique<nn::Conv2d>(child("reduce." + std::to_string(l)), from, to, 1));
    lateral.push_back(std::make_unique<nn::Conv2d>(child("lateral." + std::to_string(l)), to, to, 1));
  }
}

ImageFeatures ImageEncoder::operator()(const Tensor& image) const {
  TL_CHECK(image.rank() == 4 && image.dim(0) == 1 && image.dim(1) == 3 &&
               image.dim(2) == config.image_height && image.dim(3) == config.image_width,
           "image encoder: expected a (1, 3, " << config.image_height << ", " << config.image_width
                                               << ") image, got " << to_string(image.shape()));
  std::vector<Tensor> maps;  // strides 2, 4, 8, 16
  Tensor x = image;
  for (const auto& stage : stages) maps.push_back(x = (*stage)(x));
  ImageFeatures out;
  // (channels, rows * cols) read transposed by the GEMM: tokens = map^T W^T + b, no transpose op.
  const Tensor& coarse = maps[3];
  const Tensor flat = reshape(coarse, {coarse.dim(1), coarse.dim(2) * coarse.dim(3)});
  out.patches = add(matmul(flat, to_tokens.weight, true, true), to_tokens.bias);
  Tensor up = coarse;
  for (std::size_t l = 0; l < reduce.size(); ++l)
    up = relu(add(upsample_bilinear2x((*reduce[l])(up)), (*lateral[l])(maps[2 - l])));
  out.fine_map = fine_head(up);
  return out;
}

}  // namespace trafficloc::model
