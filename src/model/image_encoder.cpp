#include "trafficloc/model/image_encoder.hpp"

#include <cstdlib>
#include <filesystem>

#include "trafficloc/core/error.hpp"
#include "trafficloc/model/model_directories.hpp"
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
void check_image(const Tensor& image, const ModelConfig& config) {
  TL_CHECK(image.rank() == 4 && image.dim(0) == 1 && image.dim(1) == 3 &&
               image.dim(2) == config.image_height && image.dim(3) == config.image_width,
           "image encoder: expected a (1, 3, " << config.image_height << ", " << config.image_width
                                               << ") image, got " << to_string(image.shape()));
}
// (channels, rows, cols) map -> (rows * cols, out) tokens through `proj`, the GEMM reading the
// map transposed: tokens = map^T W^T + b, no transpose op.
Tensor map_to_tokens(const Tensor& map, const nn::Linear& proj) {
  const Tensor flat = reshape(map, {map.dim(1), map.dim(2) * map.dim(3)});
  return add(matmul(flat, proj.weight, true, true), proj.bias);
}
// Number of upsampling steps from the 1/16 map down to the fine stride.
int fine_levels(const ModelConfig& c) { return c.fine_stride == 2 ? 3 : 2; }
}  // namespace

ScratchImageEncoder::ScratchImageEncoder(const nn::Scope& s, const ModelConfig& c)
    : ImageEncoder(s), config(c),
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
  buffer(minus_one, "minus_one", Tensor::full(backend(), {c.image_width}, -1.0));
  fine_head.keep_f32_storage();  // the fine map is soft-argmaxed (TrafficLocNet's heads)
}

ImageFeatures ScratchImageEncoder::operator()(const Tensor& image) const {
  check_image(image, config);
  std::vector<Tensor> maps;  // strides 2, 4, 8, 16
  Tensor x = add(scale(image, 2.f / 255.f), minus_one);
  for (const auto& stage : stages) maps.push_back(x = (*stage)(x));
  ImageFeatures out;
  const Tensor& coarse = maps[3];
  out.patches = map_to_tokens(coarse, to_tokens);
  Tensor up = coarse;
  for (std::size_t l = 0; l < reduce.size(); ++l)
    up = relu(add(upsample_bilinear2x((*reduce[l])(up)), (*lateral[l])(maps[2 - l])));
  out.fine_map = fine_head(up);
  return out;
}

PretrainedImageEncoder::PretrainedImageEncoder(const nn::Scope& s, const ModelConfig& c, const std::string& dir)
    : ImageEncoder(s), config(c), backbone(child("backbone"), dir),
      to_tokens(child("to_tokens"), backbone.channels16 + backbone.channels32, c.dim),
      fine_head(child("fine_head"), backbone.channels4, c.fine_channels, 3) {
  TL_CHECK(c.fine_stride == 4, "the pretrained image encoder gives fine features at 1/4 (fine_stride 4)");
  TL_CHECK(c.image_width % 32 == 0 && c.image_height % 32 == 0,
           "the pretrained image encoder needs an input size that is a multiple of 32");
  if (c.freeze_backbone) backbone.set_frozen(true);
  fine_head.keep_f32_storage();  // the fine map is soft-argmaxed (TrafficLocNet's heads)
}

ImageFeatures PretrainedImageEncoder::operator()(const Tensor& image) const {
  check_image(image, config);
  const backbone::BackboneFeatures f = backbone.forward(image);
  ImageFeatures out;
  out.patches = map_to_tokens(concat_channels({f.stride16, upsample_bilinear2x(f.stride32)}), to_tokens);
  out.fine_map = fine_head(f.stride4);
  return out;
}

std::unique_ptr<ImageEncoder> make_image_encoder(const nn::Scope& scope, const ModelConfig& config) {
  if (config.backbone == "scratch") return std::make_unique<ScratchImageEncoder>(scope, config);
  return std::make_unique<PretrainedImageEncoder>(scope, config, backbone_directory());
}

std::string backbone_directory() {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("TRAFFICLOC_BACKBONE_DIR")) candidates.push_back(env);
  for (const fs::path& d : model_directories()) candidates.push_back(d / "centernet");
  for (const fs::path& p : candidates)
    if (fs::exists(p / "centernet.json")) return p.string();
  throw Error("pretrained backbone files not found (models/centernet/centernet.json); set TRAFFICLOC_BACKBONE_DIR");
}

}  // namespace trafficloc::model
