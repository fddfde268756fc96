#include "trafficloc/model/fusion.hpp"

#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::model {

using namespace tensor;

FusionBlock::FusionBlock(const nn::Scope& s, const ModelConfig& c)
    : Module(s), heads(c.heads), norm_image_self(child("norm_image_self"), c.dim),
      norm_points_self(child("norm_points_self"), c.dim),
      image_self(child("image_self"), c.dim, c.heads), points_self(child("points_self"), c.dim, c.heads),
      norm_image_cross(child("norm_image_cross"), c.dim), norm_points_cross(child("norm_points_cross"), c.dim),
      image_cross(child("image_cross"), c.dim, c.heads), points_cross(child("points_cross"), c.dim, c.heads),
      norm_image_mlp(child("norm_image_mlp"), c.dim), norm_points_mlp(child("norm_points_mlp"), c.dim),
      image_mlp(child("image_mlp"), c.dim, c.dim * c.mlp_ratio),
      points_mlp(child("points_mlp"), c.dim, c.dim * c.mlp_ratio) {}

FusedFeatures FusionBlock::operator()(const Tensor& image, const Tensor& points, bool want_logits) const {
  const Tensor hi = norm_image_self(image), hp = norm_points_self(points);
  Tensor img = add(image, image_self(hi, hi).out);
  Tensor pts = add(points, points_self(hp, hp).out);
  std::vector<int> all_heads;
  if (want_logits)
    for (int h = 0; h < heads; ++h) all_heads.push_back(h);
  const Tensor ci = norm_image_cross(img), cp = norm_points_cross(pts);
  AttentionResult i2p = image_cross(ci, cp, all_heads);
  AttentionResult p2i = points_cross(cp, ci, all_heads);
  img = add(img, i2p.out);
  pts = add(pts, p2i.out);
  FusedFeatures out;
  out.image = add(img, image_mlp(norm_image_mlp(img)));
  out.points = add(pts, points_mlp(norm_points_mlp(pts)));
  out.logits_i2p = i2p.logits;
  out.logits_p2i = p2i.logits;
  return out;
}

FeatureFusion::FeatureFusion(const nn::Scope& s, const ModelConfig& c) : Module(s) {
  for (int i = 0; i < c.fusion_blocks; ++i)
    blocks.push_back(std::make_unique<FusionBlock>(child("blocks." + std::to_string(i)), c));
}

FusedFeatures FeatureFusion::operator()(const Tensor& image, const Tensor& points, bool want_logits) const {
  FusedFeatures f{image, points, {}, {}};
  for (std::size_t i = 0; i < blocks.size(); ++i)
    f = (*blocks[i])(f.image, f.points, want_logits && i + 1 == blocks.size());
  return f;
}

}  // namespace trafficloc::model
