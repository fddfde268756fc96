#pragma once
// Trainable depth on the frozen backbone's maps (beyond the paper): residual blocks
// x + conv(relu(conv(x))) of 3x3 convolutions at one width. The second convolution of each block
// starts at zero, so a model given them computes exactly what it computed without them until
// they train: an --init model keeps its matches at the first step.
#include <memory>
#include <vector>

#include "trafficloc/nn/layers.hpp"

namespace trafficloc::model {

using tensor::Tensor;

class RefineBlock : public nn::Module {
 public:
  RefineBlock(const nn::Scope& scope, int64_t channels);
  Tensor operator()(const Tensor& x) const;  // (1, C, H, W) -> same shape
  nn::Conv2d conv1, conv2;
};

class RefineBlocks : public nn::Module {
 public:
  RefineBlocks(const nn::Scope& scope, int64_t channels, int count);
  Tensor operator()(const Tensor& x) const;
  std::vector<std::unique_ptr<RefineBlock>> blocks;
};

}  // namespace trafficloc::model
