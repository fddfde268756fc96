#include "trafficloc/train/train_step.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::train {

using namespace tensor;

namespace {
std::vector<double> to_f64(const Tensor& t) {
  const std::vector<float> v = t.to_host();
  return {v.begin(), v.end()};
}
Tensor upload(Backend& be, const Shape& shape, const std::vector<double>& g) {
  const std::vector<float> f(g.begin(), g.end());
  return Tensor::from_host(be, shape, std::span<const float>(f));
}
// Continuous coarse-grid position of a pixel: cell centres at integers, as soft_argmax counts.
Eigen::Vector2d cell_position(const Eigen::Vector2d& pixel, int stride) {
  return (pixel.array() + 0.5) / stride - 0.5;
}
}  // namespace

StepLosses train_step(const model::TrafficLocNet& net, const TrainingSample& s, const LossSwitches& sw,
                      std::mt19937_64& rng) {
  const model::ModelConfig& c = net.config;
  Backend& be = net.backend();
  StepLosses out;
  const model::EncodedImage enc = net.encode_image(model::image_tensor(be, s.image, net.storage()));
  const model::TileOutput t = net.match_tile(enc, s.tile, sw.gal);
  const int m = int(s.centres_tile.size()), p = c.patches();
  std::vector<std::pair<Tensor, Tensor>> seeds;

  if (sw.gal) {
    const LossGrad i2p = gal_loss(to_f64(t.logits_i2p), c.heads, s.gal.i2p, sw.gal_variant);
    const LossGrad p2i = gal_loss(to_f64(t.logits_p2i), c.heads, s.gal.p2i, sw.gal_variant);
    out.gal = i2p.loss + p2i.loss;
    seeds.push_back({t.logits_i2p, upload(be, t.logits_i2p.shape(), i2p.grad)});
    seeds.push_back({t.logits_p2i, upload(be, t.logits_p2i.shape(), p2i.grad)});
  }
  if (sw.frustum) {
    const LossGrad f = balanced_bce_with_logits(to_f64(t.frustum_logits), s.in_frustum);
    out.frustum = f.loss;
    seeds.push_back({t.frustum_logits, upload(be, t.frustum_logits.shape(), f.grad)});
  }

  // Sample kappa visible groups with distinct patches (pairs sharing a patch would be each
  // other's positives and negatives at once).
  std::vector<int> order(s.visible.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = int(i);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<const GroupCorrespondence*> chosen;
  std::set<int> used_patches;
  for (int i : order) {
    if (int(chosen.size()) >= sw.pairs) break;
    if (used_patches.insert(s.visible[i].patch_index).second) chosen.push_back(&s.visible[i]);
  }
  out.visible = int(s.visible.size());
  out.pairs = int(chosen.size());
  const int k = int(chosen.size());
  if (k >= 2) {
    std::vector<int32_t> rows(k);
    std::vector<Eigen::Vector2d> cells(k);
    for (int i = 0; i < k; ++i) {
      rows[i] = int32_t(chosen[i]->group);
      cells[i] = cell_position(chosen[i]->pixel, c.patch_stride);
    }
    {  // ICL / NCL on the unit features of the chosen groups and their patches.
      const std::vector<double> pts_all = to_f64(t.point_coarse), img_all = to_f64(t.image_coarse);
      std::vector<double> pts(std::size_t(k) * c.dim), img(std::size_t(k) * c.dim);
      std::vector<Eigen::Vector2d> patch_pos(k);
      for (int i = 0; i < k; ++i) {
        const int pi = chosen[i]->patch_index;
        patch_pos[i] = chosen[i]->patch.cast<double>();
        for (int ch = 0; ch < c.dim; ++ch) {
          pts[std::size_t(i) * c.dim + ch] = pts_all[std::size_t(rows[i]) * c.dim + ch];
          img[std::size_t(i) * c.dim + ch] = img_all[std::size_t(ch) * p + pi];
        }
      }
      ContrastiveOptions co = sw.contrastive;
      co.intra = sw.icl;
      const LossGrad cl = contrastive_loss(pts, img, c.dim, patch_pos, co);
      out.coarse = cl.loss;
      std::vector<double> gp(std::size_t(m) * c.dim, 0.0), gi(std::size_t(c.dim) * p, 0.0);
      for (int i = 0; i < k; ++i)
        for (int ch = 0; ch < c.dim; ++ch) {
          gp[std::size_t(rows[i]) * c.dim + ch] += cl.grad[std::size_t(i) * c.dim + ch];
          gi[std::size_t(ch) * p + chosen[i]->patch_index] += cl.grad[std::size_t(k + i) * c.dim + ch];
        }
      seeds.push_back({t.point_coarse, upload(be, t.point_coarse.shape(), gp)});
      seeds.push_back({t.image_coarse, upload(be, t.image_coarse.shape(), gi)});
    }
    if (sw.coarse_ce) {
      const Tensor logits = scale(gather_rows(t.similarity, rows), 1.f / c.coarse_temperature);
      std::vector<int> target(k);
      for (int i = 0; i < k; ++i) target[i] = chosen[i]->patch_index;
      const LossGrad ce = cross_entropy(to_f64(logits), p, target);
      out.coarse_ce = ce.loss;
      seeds.push_back({logits, upload(be, logits.shape(), ce.grad)});
    }
    if (sw.dta) {  // soft-argmax over each chosen group's whole similarity map
      const Tensor maps = reshape(gather_rows(t.similarity, rows), {k, c.grid_rows(), c.grid_cols()});
      const Tensor uv = soft_argmax(maps, c.coarse_temperature);
      const LossGrad d = mean_l2_distance(to_f64(uv), cells);
      out.dta = d.loss;
      seeds.push_back({uv, upload(be, uv.shape(), d.grad)});
    }
    if (sw.fine) {  // w x w window around the true fine cell, its centre shifted at random
      const int w = c.window, fw = c.fine_width(), fh = c.fine_height();
      std::uniform_int_distribution<int> shift(-(w / 2 - 1), w / 2 - 1);
      std::vector<Eigen::Vector2i> tl(k);
      std::vector<int> target(k);
      std::vector<Eigen::Vector2d> target_pos(k);
      for (int i = 0; i < k; ++i) {
        const Eigen::Vector2d f = chosen[i]->fine_pixel;
        const int gx = std::clamp(int(std::lround(f.x())), 0, fw - 1), gy = std::clamp(int(std::lround(f.y())), 0, fh - 1);
        tl[i] = {std::clamp(gx + shift(rng) - w / 2, 0, fw - w), std::clamp(gy + shift(rng) - w / 2, 0, fh - w)};
        target[i] = (gy - tl[i].y()) * w + (gx - tl[i].x());
        target_pos[i] = f - tl[i].cast<double>();
      }
      const Tensor logits = net.fine_logits(enc, t, rows, tl);
      const LossGrad ce = cross_entropy(to_f64(logits), w * w, target);
      const Tensor uv = soft_argmax(logits, 1.f);
      const LossGrad l2 = mean_l2_distance(to_f64(uv), target_pos);
      out.fine_ce = ce.loss;
      out.fine_l2 = l2.loss;
      seeds.push_back({logits, upload(be, logits.shape(), ce.grad)});
      seeds.push_back({uv, upload(be, uv.shape(), l2.grad)});
    }
  }
  TL_CHECK(!seeds.empty(), "train step: every loss is switched off");
  backward(seeds);
  return out;
}

}  // namespace trafficloc::train
