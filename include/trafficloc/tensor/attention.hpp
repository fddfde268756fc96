#pragma once
// Multi-head scaled dot-product attention, fused (online softmax) for the forward.
// q: (B, Lq, H*D), k: (B, Lk, H*D), v: (B, Lk, H*D); heads are interleaved in the channel
// dimension exactly as the Q/K/V projections produce them, so no transposes are needed.
// out: (B, Lq, H*D) = softmax(q k^T / sqrt(D)) v per head.
// logit_heads: heads whose raw logits are also returned, (B, len, Lq, Lk), UNSCALED q.k
// (no 1/sqrt(D)); they take part in backward (the Geometry-guided Attention Loss uses them).
#include <vector>

#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

struct AttentionResult {
  Tensor out;
  Tensor logits;  // undefined when no logit heads were asked for
};

AttentionResult attention(const Tensor& q, const Tensor& k, const Tensor& v, int heads,
                          const std::vector<int>& logit_heads = {});

}  // namespace trafficloc::tensor
