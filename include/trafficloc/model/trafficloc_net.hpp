#pragma once
// The whole TrafficLoc network (paper Sec. 4): image and point encoders, positional encodings,
// the Geometry-guided Feature Fusion, and the heads: in-frustum classifier, coarse cosine
// similarity between every group and every patch, and fine similarity inside a w x w window of
// the fine map. The image is encoded once and matched against any number of tiles.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "trafficloc/model/config.hpp"
#include "trafficloc/model/fusion.hpp"
#include "trafficloc/model/image_encoder.hpp"
#include "trafficloc/model/point_encoder.hpp"
#include "trafficloc/model/refine_blocks.hpp"

namespace trafficloc {
struct RgbImage;
}

namespace trafficloc::model {

struct EncodedImage {
  Tensor tokens;    // (1, patches, dim) with positional encodings
  Tensor fine_map;  // (fine_h * fine_w, fine_channels): one unit-length row per cell
};

struct TileOutput {
  Tensor frustum_logits;  // (M, 1): group inside the camera frustum (and seen)
  Tensor point_coarse;    // (M, dim), unit rows
  Tensor image_coarse;    // (dim, patches), unit columns
  Tensor similarity;      // (M, patches): cosine similarity of every group and patch
  Tensor point_fine;      // (M, fine_channels), unit rows
  Tensor image_fine_context;      // (patches, fine_channels) with config.fine_context: added to the cells of each patch
  Tensor logits_i2p, logits_p2i;  // raw cross-attention logits of the last block (training)
};

class TrafficLocNet : public nn::Module {
 public:
  TrafficLocNet(const nn::Scope& scope, const ModelConfig& config);
  // image (1, 3, H, W), RGB 0-255 (image_tensor below).
  EncodedImage encode_image(const Tensor& image) const;
  TileOutput match_tile(const EncodedImage& image, const TileInput& tile, bool want_logits) const;
  // Fine logits (rows.size(), w, w) of groups `rows` in the windows whose top-left fine-map
  // cells are `top_left` (col, row), already divided by the fine temperature.
  Tensor fine_logits(const EncodedImage& image, const TileOutput& tile, const std::vector<int32_t>& rows,
                     const std::vector<Eigen::Vector2i>& top_left) const;

  ModelConfig config;
  std::unique_ptr<ImageEncoder> image_encoder;
  PointEncoder point_encoder;
  FeatureFusion fusion;
  nn::Linear frustum_hidden, frustum_out;
  nn::Linear point_coarse_head, image_coarse_head, point_fine_head;
  std::unique_ptr<nn::Linear> fine_context_head;  // config.fine_context only
  std::unique_ptr<RefineBlocks> token_blocks, fine_blocks;  // config.token_blocks / fine_blocks > 0 only
  Tensor patch_encoding;  // (patches, dim) constant
};

// The network's input tensor from an RGB image of exactly the configured size, stored as
// `dtype` (the network's storage(), nn::Module::set_storage).
Tensor image_tensor(Backend& backend, const RgbImage& image, tensor::DType dtype);

}  // namespace trafficloc::model
