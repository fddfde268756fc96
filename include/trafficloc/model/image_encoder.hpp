#pragma once
// The image branch before the fusion: coarse patch tokens at 1/16 and a fine feature map at
// 1/fine_stride. Two encoders: the pretrained MobileNetV3 CenterNet (backbone/, frozen by
// default: its 1/16 and upsampled 1/32 maps give the tokens, its head's 1/4 map the fine
// features) and a small ResNet-style encoder trained from scratch (the backbone ablation) with
// a U-Net style upsampling path.
#include <memory>
#include <vector>

#include "trafficloc/backbone/mobilenet_backbone.hpp"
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
  using Module::Module;
  // image (1, 3, H, W), RGB values 0-255.
  virtual ImageFeatures operator()(const Tensor& image) const = 0;
};

// The encoder a config names (backbone "mobilenet" or "scratch").
std::unique_ptr<ImageEncoder> make_image_encoder(const nn::Scope& scope, const ModelConfig& config);
// Where the pretrained backbone's files are: $TRAFFICLOC_BACKBONE_DIR, else models/centernet
// next to the executable's parent folder, else the source tree's. Throws if none exists.
std::string backbone_directory();

class ScratchImageEncoder : public ImageEncoder {
 public:
  ScratchImageEncoder(const nn::Scope& scope, const ModelConfig& config);
  ImageFeatures operator()(const Tensor& image) const override;

  ModelConfig config;
  std::vector<std::unique_ptr<EncoderStage>> stages;  // strides 2, 4, 8, 16
  nn::Linear to_tokens;                               // per patch: 1/16 channels -> dim
  std::vector<std::unique_ptr<nn::Conv2d>> lateral;   // 1x1 convs of the skip maps
  std::vector<std::unique_ptr<nn::Conv2d>> reduce;    // 1x1 convs before each upsampling
  nn::Conv2d fine_head;                               // 3x3 conv to fine_channels
  Tensor minus_one;                                   // (W) of -1: 0-255 -> [-1, 1]
};

class PretrainedImageEncoder : public ImageEncoder {
 public:
  PretrainedImageEncoder(const nn::Scope& scope, const ModelConfig& config, const std::string& backbone_dir);
  ImageFeatures operator()(const Tensor& image) const override;
  ModelConfig config;
  backbone::MobileNetV3Backbone backbone;
  nn::Linear to_tokens;  // per patch: [1/16, upsampled 1/32] channels -> dim
  nn::Conv2d fine_head;  // 3x3 conv of the 1/4 map to fine_channels
};

}  // namespace trafficloc::model
