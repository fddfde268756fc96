// `trafficloc eval matches`: where the matching stands, with ground truth: in-frustum
// classification, coarse patch accuracy (cosine similarity and the last cross-attention's raw
// logits), and the pixel errors of the coarse and fine predictions, over sampled image-tile
// pairs of a split. A diagnostic for training: it needs the ground-truth poses.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "args.hpp"
#include "backend_choice.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "trafficloc/geometry/projection.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/pose/metrics.hpp"
#include "trafficloc/localize/evaluation.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/training_sample.hpp"

namespace trafficloc::cli {
namespace {

namespace fs = std::filesystem;
using namespace tensor;

int run_eval_matches(const Args& args) {
  ArgParser p(
      "trafficloc eval matches --data DIR --split val|T1-T7|... [--model FILE] [--pairs N]\n"
      "Matching quality against the ground truth over image-tile pairs (each image with its associated tiles).",
      {{"data", "dataset folder", true, ""},
       {"split", "split (val: held-out images of the train intersections)", true, "val"},
       {"model", "model file (default: the shipped model)", true, ""},
       integer_option("every", "every K-th image of the split", "20", 1),
       threads_option(),
       integer_option("top-tiles", "localization: tiles kept after ranking", "3", 1),
       number_option("frustum-threshold", "localization: in-frustum probability to keep a group", "0.5", 0, 1),
       integer_option("min-groups", "localization: groups kept at least per tile", "20", 0),
       flag_option("no-mutual", "localization: no mutual nearest neighbour check"),
       flag_option("allow-missing", "measure the intersections present when some of the split's are missing")});
  if (!p.parse(args)) return 0;
  if (p.get("data").empty()) throw UsageError("--data DIR is required");
  localize::LocalizeOptions lo;
  lo.top_tiles = p.get_int("top-tiles");
  lo.frustum_threshold = float(p.get_double("frustum-threshold"));
  lo.min_groups = p.get_int("min-groups");
  lo.mutual_check = !p.has("no-mutual");
  lo.guided.refine = false;  // the network's own matches: guided re-matching adds some near the chosen pose
  std::vector<std::string> missing;
  const auto work =
      localize::split_images(p.get("data"), p.get("split"), p.get_int("every"), 8, p.has("allow-missing"), &missing);
  if (!missing.empty())
    std::fprintf(stderr, "eval matches: WARNING: split %s covers only the intersections present: %s missing\n",
                 p.get("split").c_str(), joined(missing).c_str());
  auto backend = make_backend("cpu", {}, p.get_int("threads"));
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");
  const auto net = model::load_model(*backend, model_path);
  const model::ModelConfig& c = net->config;
  io::Dataset ds(p.get("data"));
  train::SampleOptions so;
  so.augment = false;
  double tp = 0, fp = 0, fn = 0, groups = 0, within1_cos = 0, within1_att = 0, coarse_px = 0, pairs = 0;
  std::vector<double> fine_errors;
  double loc_matches = 0, loc_right = 0, loc_conf = 0, loc_right_conf = 0, loc_images = 0, loc_ok = 0;
  for (const auto& [name, images] : work) {
    const io::IntersectionRecord rec = ds.intersection(name);
    const PointCloud map = ds.map(rec);
    const auto tiles = make_tiles(map);
    const localize::PreparedMap prepared = localize::prepare_map(c, map);
    for (std::size_t i : images) {
      const RgbImage image = ds.image(rec, i);
      const DepthMap depth = ds.depth(rec, i);
      {  // The matches the localization path hands to PnP: how many are right under the true pose.
        const localize::Localization loc = localize::localize(*net, image, rec.images[i].K, prepared, lo);
        const auto& mm = loc.matches_all;
        for (std::size_t q = 0; q < mm.pixels.size(); ++q) {
          const ProjectedPoint pr = project_point(mm.points[q], rec.images[i].K, rec.images[i].T_cam_world);
          const double err = pr.depth > 0 ? (pr.pixel - mm.pixels[q]).norm() : 1e9;
          loc_matches += 1;
          loc_right += err < 8;
          loc_right_conf += (err < 8) * double(loc.confidence[q]);
          loc_conf += loc.confidence[q];
        }
        loc_images += 1;
        loc_ok += loc.ok && pose_errors(rec.images[i].T_cam_world, loc.pose.T_cam_world).rre_euler_deg < 10;
      }
      for (const io::TileRecord& tr : rec.tiles) {
        if (std::find(tr.images.begin(), tr.images.end(), int(i)) == tr.images.end()) continue;
        const Tile* tile = find_tile(tiles, tr.min_corner);
        if (!tile) continue;
        const train::TrainingSample s = train::make_training_sample(c, image, &depth, rec.images[i].K,
                                                                    rec.images[i].T_cam_world, map, *tile, so, 1);
        if (s.visible.empty()) continue;
        NoGradGuard ng;
        const model::EncodedImage e = net->encode_image(model::image_tensor(*backend, s.image, net->storage()));
        const model::TileOutput t = net->match_tile(e, s.tile, true);
        const std::vector<float> logit = t.frustum_logits.to_host(), sim = t.similarity.to_host(), att = t.logits_p2i.to_host();
        for (std::size_t g = 0; g < logit.size(); ++g) {
          const bool pred = logit[g] > 0, truth = s.in_frustum[g];
          tp += pred && truth, fp += pred && !truth, fn += !pred && truth;
        }
        const int m = int(logit.size()), np = c.patches();
        std::vector<int32_t> rows;
        for (const auto& v : s.visible) rows.push_back(int32_t(v.group));
        const int k = int(rows.size());
        const Tensor maps = scale(reshape(gather_rows(t.similarity, rows), {k, c.grid_rows(), c.grid_cols()}), 1.f / c.coarse_temperature);
        const std::vector<float> uv = window_soft_argmax(maps, 2, 1.f).to_host();
        std::vector<Eigen::Vector2i> tl(k);
        std::vector<Eigen::Vector2d> gt_fine(k);
        for (int j = 0; j < k; ++j) {
          const GroupCorrespondence& v = s.visible[std::size_t(j)];
          auto best_of = [&](auto value) {
            int best = 0;
            for (int q = 1; q < np; ++q)
              if (value(q) > value(best)) best = q;
            return Eigen::Vector2i(best % c.grid_cols(), best / c.grid_cols());
          };
          const Eigen::Vector2i pc = best_of([&](int q) { return sim[std::size_t(v.group) * np + q]; });
          const Eigen::Vector2i pa = best_of([&](int q) {
            double a = 0;
            for (int h = 0; h < c.heads; ++h) a += att[(std::size_t(h) * m + v.group) * np + q];
            return a;
          });
          within1_cos += (pc - v.patch).cwiseAbs().maxCoeff() <= 1;
          within1_att += (pa - v.patch).cwiseAbs().maxCoeff() <= 1;
          const Eigen::Vector2d coarse_pixel((uv[2 * j] + 0.5) * c.patch_stride - 0.5, (uv[2 * j + 1] + 0.5) * c.patch_stride - 0.5);
          coarse_px += (coarse_pixel - v.pixel).norm();
          // Fine window around the true fine cell (the fine stage alone).
          const int w = c.window;
          tl[j] = {std::clamp(int(std::lround(v.fine_pixel.x())) - w / 2, 0, c.fine_width() - w),
                   std::clamp(int(std::lround(v.fine_pixel.y())) - w / 2, 0, c.fine_height() - w)};
          gt_fine[j] = v.pixel;
        }
        const std::vector<float> f = soft_argmax(net->fine_logits(e, t, rows, tl), 1.f).to_host();
        for (int j = 0; j < k; ++j) {
          const Eigen::Vector2d px((f[2 * j] + tl[j].x() + 0.5) * c.fine_stride - 0.5, (f[2 * j + 1] + tl[j].y() + 0.5) * c.fine_stride - 0.5);
          fine_errors.push_back((px - gt_fine[j]).norm());
        }
        groups += k;
        pairs += 1;
      }
    }
  }
  std::sort(fine_errors.begin(), fine_errors.end());
  const double n = std::max(1.0, groups);
  std::printf("model %s, split %s: %.0f image-tile pairs, %.0f visible groups\n", model_path.c_str(), p.get("split").c_str(), pairs, groups);
  std::printf("in-frustum: precision %.3f recall %.3f\n", tp / std::max(1.0, tp + fp), tp / std::max(1.0, tp + fn));
  std::printf("coarse patch within 1 of the truth: cosine similarity %.3f, cross-attention logits %.3f (chance %.3f)\n",
              within1_cos / n, within1_att / n, 9.0 / c.patches());
  std::printf("coarse pixel error (window soft-argmax): mean %.1f px\n", coarse_px / n);
  std::printf("fine pixel error in a window around the truth: median %.2f px (uniform guess ~%.1f px)\n",
              fine_errors.empty() ? 0.0 : fine_errors[fine_errors.size() / 2], 0.38 * c.window * c.fine_stride);
  std::printf("localization path: %.0f images, %.1f matches per image, %.3f of them within 8 px of the truth "
              "(confidence-weighted %.3f); %.0f images with RRE < 10 deg\n",
              loc_images, loc_matches / std::max(1.0, loc_images), loc_right / std::max(1.0, loc_matches),
              loc_right_conf / std::max(1e-9, loc_conf), loc_ok);
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(eval_matches, "eval matches", "matching quality against the ground truth (diagnostic)", run_eval_matches);

}  // namespace trafficloc::cli
