#include "trafficloc/model/refine_blocks.hpp"

#include <string>

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::model {

using namespace tensor;

RefineBlock::RefineBlock(const nn::Scope& s, int64_t c)
    : Module(s), conv1(child("conv1"), c, c, 3), conv2(child("conv2"), c, c, 3, 1, true, nn::Init::constant(0.f)) {}

Tensor RefineBlock::operator()(const Tensor& x) const { return add(x, conv2(relu(conv1(x)))); }

RefineBlocks::RefineBlocks(const nn::Scope& s, int64_t channels, int count) : Module(s) {
  TL_CHECK(count >= 0, "refine blocks: the count must be >= 0, got " << count);
  for (int i = 0; i < count; ++i) blocks.push_back(std::make_unique<RefineBlock>(child(std::to_string(i)), channels));
}

Tensor RefineBlocks::operator()(const Tensor& x) const {
  Tensor y = x;
  for (const auto& b : blocks) y = (*b)(y);
  return y;
}

}  // namespace trafficloc::model
