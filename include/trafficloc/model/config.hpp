#pragma once
// The network's dimensions. Two presets share one code path:
//   paper: the paper's settings (288 x 512 input, N = 20480 points, M = 512 groups, C = 256,
//          4 fusion blocks, 4 heads, fine features at 1/2 with 64 channels, window 8);
//   edge:  the default, sized for a 2-core CPU and small GPUs (docs/model.md says why).
#include <string>

namespace trafficloc::model {

struct ModelConfig {
  std::string preset = "edge";
  int image_width = 512, image_height = 288;
  int patch_stride = 16;            // coarse image patches (the encoder's 1/16 map)
  // "mobilenet": the pretrained MobileNetV3 CenterNet (models/centernet); "scratch": a small
  // ResNet-style encoder trained here (encoder_channels at strides 2, 4, 8, 16).
  std::string backbone = "mobilenet";
  bool freeze_backbone = true;
  int encoder_channels[4] = {16, 32, 64, 128};
  int fine_stride = 4;     // fine image features at 1/fine_stride of the input
  int fine_channels = 32;  // C'
  int window = 8;          // fine window side w, in fine-map cells
  int points = 4096;       // N points per tile
  int groups = 256;        // M point groups (FPS centres)
  int knn = 16;            // neighbours of a centre in the local point layers
  int point_channels = 64;  // per-point PointNet features
  int local_layers = 2;     // kNN layers over the group centres
  int dim = 128;            // C: fused feature width
  int heads = 4;
  int fusion_blocks = 2;    // N_c
  int mlp_ratio = 2;
  float coarse_temperature = 0.05f;  // softmax temperature of the cosine similarity maps
  float fine_temperature = 0.1f;
  // The fused image tokens fed top-down into the fine map: a linear map of each patch's fused
  // token is added to the fine features of its cells before fine matching (per tile, so the
  // fine step sees the fusion's context). Off in models made before it; a new head starts at
  // zero, so a model given it matches as before until it trains.
  bool fine_context = false;
  // Trainable depth on the frozen backbone (refine_blocks.hpp): residual 3x3 blocks on the
  // coarse tokens at 1/16 (width dim) and on the fine map (width fine_channels). 0 in models
  // made before them; new blocks start as the identity.
  int token_blocks = 0;
  int fine_blocks = 0;

  int grid_cols() const { return image_width / patch_stride; }
  int grid_rows() const { return image_height / patch_stride; }
  int patches() const { return grid_cols() * grid_rows(); }
  int fine_width() const { return image_width / fine_stride; }
  int fine_height() const { return image_height / fine_stride; }
};

// "edge" or "paper"; throws trafficloc::Error for other names.
ModelConfig model_preset(const std::string& name);
// Checks every dimension (positive, divisible where the network needs it); throws
// trafficloc::Error naming the first bad one.
void validate(const ModelConfig& config);
std::string to_json(const ModelConfig& config);
// Throws trafficloc::Error for malformed JSON or missing fields.
ModelConfig model_config_from_json(const std::string& json);

}  // namespace trafficloc::model
