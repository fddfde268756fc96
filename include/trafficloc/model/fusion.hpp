#pragma once
// Geometry-guided Feature Fusion (paper Sec. 4.2): N_c blocks, each self-attention within each
// modality, then cross-attention both ways (image -> points and points -> image, both from the
// block's self-attended features), then an MLP per modality; pre-norm residual layers. The last
// block also returns the raw (unscaled) q.k logits of its cross-attentions for the
// Geometry-guided Attention Loss.
#include <memory>
#include <vector>

#include "trafficloc/model/config.hpp"
#include "trafficloc/nn/layers.hpp"

namespace trafficloc::model {

using tensor::Tensor;

struct FusedFeatures {
  Tensor image;   // (1, patches, dim)
  Tensor points;  // (1, M, dim)
  Tensor logits_i2p;  // (1, heads, patches, M) raw logits of the last block, when asked for
  Tensor logits_p2i;  // (1, heads, M, patches)
};

class FusionBlock : public nn::Module {
 public:
  FusionBlock(const nn::Scope& scope, const ModelConfig& config);
  FusedFeatures operator()(const Tensor& image, const Tensor& points, bool want_logits) const;

  int heads;
  nn::LayerNorm norm_image_self, norm_points_self;
  nn::MultiHeadAttention image_self, points_self;
  nn::LayerNorm norm_image_cross, norm_points_cross;
  nn::MultiHeadAttention image_cross, points_cross;  // queries from images / from points
  nn::LayerNorm norm_image_mlp, norm_points_mlp;
  nn::Mlp image_mlp, points_mlp;
};

class FeatureFusion : public nn::Module {
 public:
  FeatureFusion(const nn::Scope& scope, const ModelConfig& config);
  // image (1, patches, dim) and points (1, M, dim), positional encodings already added.
  FusedFeatures operator()(const Tensor& image, const Tensor& points, bool want_logits) const;
  std::vector<std::unique_ptr<FusionBlock>> blocks;
};

}  // namespace trafficloc::model
