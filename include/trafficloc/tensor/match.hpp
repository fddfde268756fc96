#pragma once
// Matching ops: cosine similarity between vectors and a feature map, soft-argmax.
// Map coordinates are (u, v) = (column, row) in cells of the map.
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

// vectors (M, C), feature map (C, H, W) -> (M, H, W) cosine similarities.
Tensor cosine_similarity_map(const Tensor& vectors, const Tensor& feature_map);
// scores (M, H, W) -> (M, 2): expectation of (u, v) under softmax(scores / temperature).
Tensor soft_argmax(const Tensor& scores, float temperature = 1.f);
// scores (M, H, W) -> (M, 2): soft-argmax inside the (2r+1)^2 window around each map's argmax
// (the argmax itself is not differentiated; the window is clipped at the borders).
Tensor window_soft_argmax(const Tensor& scores, int radius, float temperature = 1.f);

}  // namespace trafficloc::tensor
