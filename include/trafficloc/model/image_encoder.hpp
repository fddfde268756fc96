#pragma once
// The image branch before the fusion: a small ResNet-style encoder (trained from scratch) whose
// 1/16 map gives the coarse patch tokens and whose U-Net style upsampling path gives the fine
// feature map at 1/fine_stride.
#include <memory>
#include <vector>

#include "trafficloc/model/config.hpp"
#include "trafficloc/nn/layers.hpp"

namespace trafficloc::model {

using tensor::Tensor;

// x -> relu(x + conv(relu(conv(x))))
class ResidualBlock : public nn::Module {
 public:
  ResidualBlock(const nn::Scope& scope, int64_t channels);
  Tensor operator()(const Tensor& x) const;
  nn::Conv2d conv1, conv2;
};

// One stride-2 stage: conv 3x3 stride 2 + ReLU, then a residual block.
class EncoderStage : public nn::Module {
 public:
  EncoderStage(const nn::Scope& scope, int64_t in, int64_t out);
  Tensor operator()(const Tensor& x) const;
  nn::Conv2d down;
  ResidualBlock block;
};

struct ImageFeatures {
  Tensor patches;   // (patches, dim): coarse tokens, row-major over the grid, before encodings
  Tensor fine_map;  // (1, fine_channels, H / fine_stride, W / fine_stride)
};

class ImageEncoder : public nn::Module {
 public:
  ImageEncoder(const nn::Scope& scope, const ModelConfig& config);
  // image (1, 3, H, W), values normalised to [-1, 1].
  ImageFeatures operator()(const Tensor& image) const;

  ModelConfig config;
  std::vector<std::unique_ptr<EncoderStage>> stages;  // strides 2, 4, 8, 16
  nn::Linear to_tokens;                               // per patch: 1/16 channels -> dim
  std::vector<std::unique_ptr<nn::Conv2d>> lateral;   // 1x1 convs of the skip maps
  std::vector<std::unique_ptr<nn::Conv2d>> reduce;    // 1x1 convs before each upsampling
  nn::Conv2d fine_head;                               // 3x3 conv to fine_channels
};

}  // namespace trafficloc::model
