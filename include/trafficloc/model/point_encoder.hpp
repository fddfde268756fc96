#pragma once
// The point branch before the fusion (paper Sec. 4.1): a PointNet on every point (its position
// and its offset to its group centre), max-pooled into the M nearest-centre groups, then local
// layers over each centre's k nearest centres (relative-position edge features, max
// aggregation, residual + LayerNorm) that give the group features their neighbourhood.
// The grouping itself (FPS, nearest centre, kNN) is host work: geometry/tile_groups.hpp.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "trafficloc/geometry/tile_groups.hpp"
#include "trafficloc/model/config.hpp"
#include "trafficloc/nn/layers.hpp"

namespace trafficloc::model {

using tensor::Tensor;

// A tile as the network sees it: N points in the normalised frame and their groups.
struct TileInput {
  std::vector<Eigen::Vector3f> points;
  TileGroups groups;
};

// One layer over the kNN graph of the centres:
// h_i <- LN(h_i + max_j W_c relu(W_a h_j + W_b h_i + W_p (c_j - c_i))).
class LocalPointLayer : public nn::Module {
 public:
  LocalPointLayer(const nn::Scope& scope, int64_t dim);
  Tensor operator()(const Tensor& h, std::span<const int32_t> neighbour_rows,
                    std::span<const int32_t> centre_rows, const Tensor& relative_positions) const;
  nn::Linear neighbour, centre, position, out;
  nn::LayerNorm norm;
};

struct PointFeatures {
  Tensor groups;  // (M, dim)
  Tensor points;  // (N, point_channels): per-point PointNet features (fine matching uses them)
};

class PointEncoder : public nn::Module {
 public:
  PointEncoder(const nn::Scope& scope, const ModelConfig& config);
  PointFeatures operator()(const TileInput& tile) const;

  ModelConfig config;
  nn::Linear point1, point2;          // PointNet: 6 -> point_channels / 2 -> point_channels
  nn::Linear group_in, centre_in;     // pooled features and centre position -> dim
  nn::LayerNorm group_norm;
  std::vector<std::unique_ptr<LocalPointLayer>> local;
};

}  // namespace trafficloc::model
