#pragma once
// The small models the model-file seeds are written from and the fuzz entry loads into.
#include "trafficloc/model/config.hpp"
#include "trafficloc/nn/layers.hpp"
#include "trafficloc/nn/module.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::fuzz {

// Two linear layers, a parameter and a buffer outside them: what a checkpoint is loaded into.
struct TinyCheckpointModel : nn::Module {
  explicit TinyCheckpointModel(const nn::Scope& s)
      : Module(s), fc1(child("fc1"), 3, 4), fc2(child("fc2"), 4, 2) {
    parameter(scale, "scale", {1}, nn::Init::constant(1.f));
    buffer(offset, "offset", tensor::Tensor::full(backend(), {2}, 0.25));
  }
  nn::Linear fc1, fc2;
  tensor::Tensor scale, offset;
};

// The smallest network config validate() accepts with the scratch backbone (no files needed).
inline model::ModelConfig tiny_network_config() {
  model::ModelConfig c;
  c.preset = "edge";
  c.backbone = "scratch";
  c.freeze_backbone = false;
  c.image_width = 64;
  c.image_height = 32;
  for (int& ch : c.encoder_channels) ch = 4;
  c.fine_stride = 4;
  c.fine_channels = 4;
  c.window = 2;
  c.points = 32;
  c.groups = 8;
  c.knn = 4;
  c.point_channels = 4;
  c.local_layers = 1;
  c.dim = 8;
  c.heads = 2;
  c.fusion_blocks = 1;
  c.mlp_ratio = 1;
  return c;
}

}  // namespace trafficloc::fuzz
