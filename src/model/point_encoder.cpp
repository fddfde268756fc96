#include "trafficloc/model/point_encoder.hpp"

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::model {

using namespace tensor;

LocalPointLayer::LocalPointLayer(const nn::Scope& s, int64_t dim)
    : Module(s), neighbour(child("neighbour"), dim, dim), centre(child("centre"), dim, dim, false),
      position(child("position"), 3, dim, false), out(child("out"), dim, dim), norm(child("norm"), dim) {}

Tensor LocalPointLayer::operator()(const Tensor& h, std::span<const int32_t> neighbour_rows,
                                   std::span<const int32_t> centre_rows,
                                   const Tensor& relative_positions) const {
  // The projections run on the M centres; only their sums are formed per edge.
  const Tensor edge = relu(add(add(gather_rows(neighbour(h), neighbour_rows), gather_rows(centre(h), centre_rows)),
                               position(relative_positions)));
  std::vector<int32_t> edge_group(centre_rows.begin(), centre_rows.end());
  const Tensor pooled = scatter_rows(out(edge), edge_group, h.dim(0), ScatterMode::Max);
  return norm(add(h, pooled));
}

PointEncoder::PointEncoder(const nn::Scope& s, const ModelConfig& c)
    : Module(s), config(c), point1(child("point1"), 6, c.point_channels / 2),
      point2(child("point2"), c.point_channels / 2, c.point_channels),
      group_in(child("group_in"), c.point_channels, c.dim), centre_in(child("centre_in"), 3, c.dim, false),
      group_norm(child("group_norm"), c.dim) {
  for (int i = 0; i < c.local_layers; ++i)
    local.push_back(std::make_unique<LocalPointLayer>(child("local." + std::to_string(i)), c.dim));
}

PointFeatures PointEncoder::operator()(const TileInput& tile) const {
  const auto& g = tile.groups;
  const std::size_t n = tile.points.size(), m = g.centres.size();
  TL_CHECK(n > 0 && m > 0 && g.groups.group_of_point.size() == n, "point encoder: tile has no points or groups");
  // Host-built inputs: each point's position and its offset to its centre.
  std::vector<float> in(n * 6);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = tile.points[i];
    const Eigen::Vector3f d = p - g.centres[g.groups.group_of_point[i]];
    for (int a = 0; a < 3; ++a) {
      in[i * 6 + a] = p[a];
      in[i * 6 + 3 + a] = 8.f * d[a];  // offsets are ~0.05 units: bring them to ~1
    }
  }
  std::vector<float> centres(m * 3);
  for (std::size_t j = 0; j < m; ++j)
    for (int a = 0; a < 3; ++a) centres[j * 3 + a] = g.centres[j][a];
  const Tensor x = host_tensor({int64_t(n), 6}, in);
  PointFeatures out;
  out.points = point2(point1(x, Activation::ReLU), Activation::ReLU);
  std::vector<int32_t> group_of_point(g.groups.group_of_point.begin(), g.groups.group_of_point.end());
  const Tensor pooled = scatter_rows(out.points, group_of_point, int64_t(m), ScatterMode::Max);
  const Tensor c = host_tensor({int64_t(m), 3}, centres);
  Tensor h = group_norm(add(group_in(pooled), centre_in(c)));
  if (!local.empty()) {
    TL_CHECK(g.k >= std::size_t(config.knn) && g.centre_knn.size() == m * g.k,
             "point encoder: the tile's groups need " << config.knn << " neighbours per centre");
    const std::size_t k = std::size_t(config.knn);
    std::vector<int32_t> nb(m * k), self(m * k);
    std::vector<float> rel(m * k * 3);
    for (std::size_t j = 0; j < m; ++j)
      for (std::size_t e = 0; e < k; ++e) {
        const std::uint32_t other = g.centre_knn[j * g.k + e];
        nb[j * k + e] = int32_t(other);
        self[j * k + e] = int32_t(j);
        const Eigen::Vector3f d = g.centres[other] - g.centres[j];
        for (int a = 0; a < 3; ++a) rel[(j * k + e) * 3 + a] = 4.f * d[a];
      }
    const Tensor relative = host_tensor({int64_t(m * k), 3}, rel);
    for (const auto& layer : local) h = (*layer)(h, nb, self, relative);
  }
  out.groups = h;
  return out;
}

}  // namespace trafficloc::model
