// Cosine similarity maps and soft-argmax.
#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/elementwise.hpp"
#include "trafficloc/tensor/match.hpp"
#include "trafficloc/tensor/matmul.hpp"
#include "trafficloc/tensor/norm.hpp"
#include "trafficloc/tensor/shape_ops.hpp"
#include "trafficloc/tensor/softmax.hpp"

namespace trafficloc::tensor {

using namespace detail;

Tensor cosine_similarity_map(const Tensor& vectors, const Tensor& fmap) {
  check_real(vectors, "cosine_similarity_map");
  check_real(fmap, "cosine_similarity_map");
  TL_CHECK(vectors.rank() == 2 && fmap.rank() == 3 && vectors.dim(1) == fmap.dim(0),
           "cosine_similarity_map: wants vectors (M, C) and a map (C, H, W), got "
               << to_string(vectors.shape()) << " and " << to_string(fmap.shape()));
  const int64_t C = fmap.dim(0), H = fmap.dim(1), W = fmap.dim(2);
  Tensor vn = l2_normalize(vectors, 1, 1e-8f);
  Tensor fn = l2_normalize(reshape(fmap, {C, H * W}), 0, 1e-8f);
  return reshape(matmul(vn, fn), {vectors.dim(0), H, W});
}

Tensor soft_argmax(const Tensor& scores, float temperature) {
  check_real(scores, "soft_argmax");
  TL_CHECK(scores.rank() == 3 && scores.dim(1) > 0 && scores.dim(2) > 0,
           "soft_argmax: scores must be (M, H, W), got " << to_string(scores.shape()));
  TL_CHECK(temperature > 0, "soft_argmax: temperature must be positive");
  const int64_t M = scores.dim(0), H = scores.dim(1), W = scores.dim(2);
  std::vector<double> grid(static_cast<std::size_t>(H * W * 2));
  for (int64_t y = 0; y < H; ++y)
    for (int64_t x = 0; x < W; ++x) {
      grid[2 * (y * W + x)] = double(x);
      grid[2 * (y * W + x) + 1] = double(y);
    }
  Tensor g = Tensor::from_host_as(scores.backend(), {H * W, 2}, grid, scores.dtype());
  Tensor p = softmax(scale(reshape(scores, {M, H * W}), 1.f / temperature));
  return matmul(p, g);
}

Tensor window_soft_argmax(const Tensor& scores, int radius, float temperature) {
  check_real(scores, "window_soft_argmax");
  TL_CHECK(scores.rank() == 3 && scores.dim(1) > 0 && scores.dim(2) > 0,
           "window_soft_argmax: scores must be (M, H, W), got " << to_string(scores.shape()));
  TL_CHECK(radius >= 0, "window_soft_argmax: negative radius");
  TL_CHECK(temperature > 0, "window_soft_argmax: temperature must be positive");
  const int64_t M = scores.dim(0), H = scores.dim(1), W = scores.dim(2);
  const float inv_t = 1.f / temperature;
  Tensor y = empty_like(scores, {M, 2}, scores.dtype());
  Tensor centre = empty_like(scores, {std::max<int64_t>(M, 1)}, DType::I32);
  if (M) kernels_for(scores).window_soft_argmax(scores, y, centre, M, H, W, radius, inv_t);
  if (should_record({&scores})) {
    record("window_soft_argmax", {scores}, {&y},
           [scores, centre, y = y.detach(), M, H, W, radius, inv_t](const std::vector<Tensor>& g) {
             Tensor gs = empty_like(scores);
             if (M) kernels_for(scores).window_soft_argmax_backward(scores, centre, y, g[0], gs, M, H, W, radius, inv_t);
             return std::vector<Tensor>{gs};
           });
  }
  return y;
}

}  // namespace trafficloc::tensor
