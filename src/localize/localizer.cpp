#include "trafficloc/localize/localizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/augmentation.hpp"
#include "trafficloc/model/network_input.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::localize {

using namespace tensor;

namespace {
double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}
double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// The network's evidence about one tile: its groups in the world and, per group, the in-frustum
// probability and the softmax over patches of the coarse similarity (the pose score's input).
TileEvidence tile_evidence(const model::TileInput& input, const TileNormalisation& norm,
                           const std::vector<float>& logits, const std::vector<float>& similarity, int patches,
                           float temperature) {
  TileEvidence e;
  const std::size_t m = logits.size();
  e.centres.reserve(m);
  for (std::size_t g = 0; g < m; ++g) {
    e.centres.push_back(norm.to_world(input.groups.centres[g]).cast<double>());
    e.in_frustum.push_back(float(sigmoid(logits[g])));
  }
  e.patch_probability.resize(m * std::size_t(patches));
  for (std::size_t g = 0; g < m; ++g) {
    const float* r = &similarity[g * patches];
    float* p = &e.patch_probability[g * patches];
    const float top = *std::max_element(r, r + patches);
    double sum = 0;
    for (int q = 0; q < patches; ++q) sum += p[q] = std::exp((r[q] - top) / temperature);
    for (int q = 0; q < patches; ++q) p[q] = float(p[q] / sum);
  }
  return e;
}

// The groups of `rows` (similarity rows of `patches` values) that are their best patch's best group.
std::vector<int32_t> mutual_nearest(const std::vector<float>& sim, int patches, const std::vector<int32_t>& rows) {
  std::vector<int> best_patch(rows.size());
  std::vector<float> patch_best(std::size_t(patches), -2.f);
  std::vector<int> patch_owner(std::size_t(patches), -1);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const float* r = &sim[std::size_t(rows[i]) * patches];
    best_patch[i] = int(std::max_element(r, r + patches) - r);
    for (int q = 0; q < patches; ++q)
      if (r[q] > patch_best[std::size_t(q)]) patch_best[std::size_t(q)] = r[q], patch_owner[std::size_t(q)] = int(i);
  }
  std::vector<int32_t> kept;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (patch_owner[std::size_t(best_patch[i])] == int(i)) kept.push_back(rows[i]);
  return kept;
}

}  // namespace

PreparedMap prepare_map(const model::ModelConfig& config, const PointCloud& map, const MapOptions& options) {
  TL_CHECK(!map.empty(), "the map has no points");
  for (const Eigen::Vector3f& p : map.xyz) TL_CHECK(p.allFinite(), "the map has a non-finite point");
  PreparedMap out;
  out.ground = GroundHeight(map);
  for (Tile& t : make_tiles(map, options.tiling)) {
    if (options.prior) {
      const Eigen::Vector3f c = t.centre();
      if ((Eigen::Vector2d(c.x(), c.y()) - *options.prior).norm() > options.prior_radius) continue;
    }
    model::PreparedTile pt = model::prepare_tile(config, map, t, options.seed + out.tiles.size());
    out.inputs.push_back(std::move(pt.input));
    out.normalisations.push_back(pt.normalisation);
    out.tiles.push_back(std::move(t));
  }
  TL_CHECK(!out.tiles.empty(), "the map has no tile with at least " << options.tiling.min_points
                                                                     << " points" << (options.prior ? " near the prior" : ""));
  return out;
}

void check_intrinsics(const Intrinsics& K, int width, int height) {
  TL_CHECK(K.fx > 0 && K.fy > 0 && std::isfinite(K.fx) && std::isfinite(K.fy),
           "the intrinsics must have positive focal lengths, got fx " << K.fx << ", fy " << K.fy);
  TL_CHECK(K.width == width && K.height == height,
           "the intrinsics are for a " << K.width << "x" << K.height << " image, the image is " << width << "x" << height);
  TL_CHECK(std::isfinite(K.cx) && std::isfinite(K.cy) && K.cx >= -0.5 && K.cx <= width - 0.5 && K.cy >= -0.5 &&
               K.cy <= height - 0.5,
           "the principal point (" << K.cx << ", " << K.cy << ") lies outside the " << width << "x" << height << " image");
}

Verdict verdict_of(const PoseEstimate& pose, std::size_t matches, int image_width, const VerdictThresholds& t) {
  if (!pose.ok()) return {"failed", pose.reason.empty() ? "no pose" : pose.reason};
  const double n = double(pose.inlier_count()), share = matches ? n / double(matches) : 0;
  const double reprojection = pose.reprojection.median / std::max(image_width, 1);
  if (!(reprojection <= t.uncertain_median_reprojection))
    return {"failed", "median reprojection error " + std::to_string(pose.reprojection.median) + " px"};
  if (n < t.uncertain_inliers) return {"failed", std::to_string(pose.inlier_count()) + " inliers"};
  if (n >= t.ok_inliers && share >= t.ok_inlier_share && reprojection <= t.ok_median_reprojection) return {"ok", ""};
  return {"uncertain",
          std::to_string(pose.inlier_count()) + " inliers (" + std::to_string(int(std::lround(100 * share))) +
              " % of the matches), median reprojection error " + std::to_string(pose.reprojection.median) + " px"};
}

Verdict verdict_of_hypothesis(const PoseHypothesis& chosen, double margin, const PoseEstimate& pose, int image_width,
                              const VerdictThresholds& t) {
  if (!pose.ok()) return {"failed", pose.reason.empty() ? "no pose" : pose.reason};
  auto fixed = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v);
    return std::string(b);
  };
  auto fixed2 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return std::string(b);
  };
  const double reprojection = pose.reprojection.median / std::max(image_width, 1);
  if (!(reprojection <= t.uncertain_median_reprojection))
    return {"failed", "median reprojection error " + fixed(pose.reprojection.median) + " px"};
  if (!(margin >= t.failed_score_margin))
    return {"failed",
            "another camera pose explains the network's evidence as well (score margin " + fixed2(margin) + ")"};
  const double per_group = chosen.score.similarity / std::max(1, chosen.score.groups_in_image);
  if (margin >= t.ok_score_margin && per_group >= t.ok_similarity_per_group &&
      int(chosen.pose.inlier_count()) >= t.ok_network_inliers && reprojection <= t.ok_median_reprojection)
    return {"ok", ""};
  return {"uncertain", "score margin " + fixed2(margin) + ", coarse similarity " + fixed2(per_group) + " per group, " +
                           std::to_string(chosen.pose.inlier_count()) + " inliers among the network's matches"};
}

double pnp_threshold_px(const LocalizeOptions& options, int width) {
  return options.reprojection_threshold > 0 ? options.reprojection_threshold : std::max(3.0, 0.01 * width);
}

bool camera_inside_map(const Eigen::Vector3d& centre, const PreparedMap& map, double margin) {
  for (const Tile& t : map.tiles) {
    const Eigen::Vector3d lo = t.min_corner.cast<double>().array() - margin, hi = lo.array() + t.size + 2 * margin;
    if ((centre.array() >= lo.array()).all() && (centre.array() <= hi.array()).all()) return true;
  }
  return false;
}

Localization localize(const model::TrafficLocNet& net, const RgbImage& image, const std::optional<Intrinsics>& K,
                      const PreparedMap& map, const LocalizeOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  const model::ModelConfig& c = net.config;
  TL_CHECK(image.width > 0 && image.height > 0, "the image is empty");
  if (K) check_intrinsics(*K, image.width, image.height);
  const model::ImageWindow win = model::network_window(image.width, image.height, c);
  // Upsampling a smaller image invents the detail the network matches on.
  TL_CHECK(win.w * 4 >= c.image_width && win.h * 4 >= c.image_height,
           "the image is " << image.width << "x" << image.height << ": the network needs at least " << c.image_width / 4
                           << "x" << c.image_height / 4 << " pixels (a quarter of its " << c.image_width << "x"
                           << c.image_height << " input per side)");
  check_camera_prior(o.prior);
  TL_CHECK(o.reprojection_threshold <= kMaxReprojectionShare * image.width,
           "the reprojection threshold " << o.reprojection_threshold << " px exceeds " << 100 * kMaxReprojectionShare
                                         << " % of the image width (" << kMaxReprojectionShare * image.width << " px)");
  Backend& be = net.backend();
  NoGradGuard no_grad;
  const RgbImage net_image = crop_resize(image, win.x0, win.y0, win.w, win.h, c.image_width, c.image_height);
  // Network pixels back to the input image (resize_intrinsics' pixel-centre convention).
  const NetworkCrop crop{double(win.x0), double(win.y0), double(win.w) / c.image_width, double(win.h) / c.image_height,
                         c.image_width,  c.image_height};

  Localization out;
  auto t0 = std::chrono::steady_clock::now();
  const model::EncodedImage enc = net.encode_image(model::image_tensor(be, net_image, net.storage()));
  be.finish();
  out.times.image_encoder_ms = ms_since(t0);
  if (o.after_stage) o.after_stage("image encoder");

  t0 = std::chrono::steady_clock::now();
  struct Candidate {
    TileMatches matches;
    std::vector<float> confidence;
    double score = 0;
    std::optional<TileEvidence> evidence;     // kept for the tiles that may be used...
    std::optional<model::TileOutput> output;  // ...with the network's outputs (guided matching)
  };
  std::vector<Candidate> cand(map.tiles.size());
  std::vector<std::size_t> with_evidence;
  for (std::size_t ti = 0; ti < map.tiles.size(); ++ti) {
    const model::TileOutput t = net.match_tile(enc, map.inputs[ti], false);
    const std::vector<float> logit = t.frustum_logits.to_host();
    const int m = int(logit.size());
    std::vector<int> order(m);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return logit[a] > logit[b]; });
    std::vector<int32_t> rows;
    for (int g : order)
      if (sigmoid(logit[g]) > o.frustum_threshold || int(rows.size()) < o.min_groups) rows.push_back(g);
    const std::vector<float> sim = t.similarity.to_host();
    if (o.mutual_check) rows = mutual_nearest(sim, c.patches(), rows);
    if (rows.empty()) continue;
    const int k = int(rows.size());
    const Tensor maps = scale(reshape(gather_rows(t.similarity, rows), {k, c.grid_rows(), c.grid_cols()}),
                              1.f / c.coarse_temperature);
    const std::vector<float> coarse = window_soft_argmax(maps, o.coarse_radius, 1.f).to_host();
    const std::vector<float> best = max(reshape(gather_rows(t.similarity, rows), {k, c.patches()}), 1).values.to_host();
    std::vector<Eigen::Vector2i> tl(k);
    for (int i = 0; i < k; ++i) {
      // Coarse cell -> network pixel -> fine cell; the window centred there.
      const double pu = (coarse[2 * i] + 0.5) * c.patch_stride - 0.5, pv = (coarse[2 * i + 1] + 0.5) * c.patch_stride - 0.5;
      tl[i] = fine_window_at(c, pu, pv);
    }
    const std::vector<float> fine = soft_argmax(net.fine_logits(enc, t, rows, tl), 1.f).to_host();
    Candidate& cd = cand[ti];
    const TileNormalisation& norm = map.normalisations[ti];
    for (int i = 0; i < k; ++i) {
      const double fu = fine[2 * i] + tl[i].x(), fv = fine[2 * i + 1] + tl[i].y();
      const double pu = (fu + 0.5) * c.fine_stride - 0.5, pv = (fv + 0.5) * c.fine_stride - 0.5;
      const float p = float(sigmoid(logit[rows[i]]));
      cd.matches.pixels.push_back(crop.to_input(pu, pv));
      cd.matches.points.push_back(norm.to_world(map.inputs[ti].groups.centres[std::size_t(rows[i])]).cast<double>());
      cd.confidence.push_back(p * std::max(0.f, best[i]));
      if (p > o.frustum_threshold) cd.score += p * std::max(0.f, best[i]);
    }
    if (o.patches_per_group > 1) {
      // The next best patches of each group, at least 3 patches from the ones taken: more right
      // matches for the hypotheses, at a lower inlier ratio (they do not count in the ranking).
      std::vector<int32_t> rows2;
      std::vector<Eigen::Vector2i> tl2;
      std::vector<float> conf2;
      const int gc = c.grid_cols(), P = c.patches();
      for (int i = 0; i < k; ++i) {
        std::vector<float> row(sim.begin() + std::ptrdiff_t(rows[i]) * P,
                               sim.begin() + std::ptrdiff_t(rows[i] + 1) * P);
        std::vector<Eigen::Vector2i> taken{{int(std::lround(coarse[2 * i])), int(std::lround(coarse[2 * i + 1]))}};
        for (int extra = 1; extra < o.patches_per_group; ++extra) {
          for (int q = 0; q < P; ++q)
            for (const Eigen::Vector2i& near : taken)
              if (std::abs(q % gc - near.x()) <= 2 && std::abs(q / gc - near.y()) <= 2) row[std::size_t(q)] = -2.f;
          const int q = int(std::max_element(row.begin(), row.end()) - row.begin());
          if (row[std::size_t(q)] <= -2.f) break;
          taken.push_back({q % gc, q / gc});
          const double pu = (q % gc + 0.5) * c.patch_stride - 0.5, pv = (q / gc + 0.5) * c.patch_stride - 0.5;
          rows2.push_back(rows[i]);
          tl2.push_back(fine_window_at(c, pu, pv));
          conf2.push_back(float(sigmoid(logit[rows[i]])) * std::max(0.f, row[std::size_t(q)]));
        }
      }
      if (!rows2.empty()) {
        const std::vector<float> fine2 = soft_argmax(net.fine_logits(enc, t, rows2, tl2), 1.f).to_host();
        for (std::size_t i = 0; i < rows2.size(); ++i) {
          const double fu = fine2[2 * i] + tl2[i].x(), fv = fine2[2 * i + 1] + tl2[i].y();
          cd.matches.pixels.push_back(
              crop.to_input((fu + 0.5) * c.fine_stride - 0.5, (fv + 0.5) * c.fine_stride - 0.5));
          cd.matches.points.push_back(
              norm.to_world(map.inputs[ti].groups.centres[std::size_t(rows2[i])]).cast<double>());
          cd.confidence.push_back(conf2[i]);
        }
      }
    }
    if (o.choice == PoseChoice::score) {
      // Evidence only for the tiles ranked high enough so far (or given): bounded memory on a
      // large map.
      const bool given =
          o.given_tiles && std::find(o.given_tiles->begin(), o.given_tiles->end(), int(ti)) != o.given_tiles->end();
      if (given || !o.given_tiles) {
        cd.evidence = tile_evidence(map.inputs[ti], norm, logit, sim, c.patches(), c.coarse_temperature);
        if (o.guided.refine) cd.output = t;
        with_evidence.push_back(ti);
      }
      if (!o.given_tiles && int(with_evidence.size()) > o.top_tiles) {
        auto lowest = std::min_element(with_evidence.begin(), with_evidence.end(),
                                       [&](std::size_t a, std::size_t b) { return cand[a].score < cand[b].score; });
        cand[*lowest].evidence.reset();
        cand[*lowest].output.reset();
        with_evidence.erase(lowest);
      }
    }
  }
  out.times.tiles_ms = ms_since(t0);
  if (o.after_stage) o.after_stage("tiles");

  // Rank tiles, keep the best few.
  std::vector<int> rank(cand.size());
  std::iota(rank.begin(), rank.end(), 0);
  std::sort(rank.begin(), rank.end(), [&](int a, int b) { return cand[a].score > cand[b].score; });
  std::vector<TileMatches> used;
  std::vector<int> used_tiles;
  std::vector<std::size_t> used_summary;  // each used tile's entry in out.tiles
  if (o.given_tiles)
    for (int t : *o.given_tiles)
      TL_CHECK(t >= 0 && t < int(cand.size()),
               "localize: given tile " << t << " of a map with " << cand.size() << " tiles");
  for (int r : rank) {
    TileMatchSummary s;
    s.tile = r;
    s.score = cand[r].score;
    s.groups = int(cand[r].matches.pixels.size());
    s.used = o.given_tiles ? std::find(o.given_tiles->begin(), o.given_tiles->end(), r) != o.given_tiles->end()
                           : int(used.size()) < o.top_tiles;
    if (s.used) {
      used_summary.push_back(out.tiles.size());
      used.push_back(cand[r].matches);
      if (o.prosac) used.back().quality = cand[r].confidence;
      used_tiles.push_back(r);
    }
    out.tiles.push_back(s);
  }

  t0 = std::chrono::steady_clock::now();
  PnpOptions pnp;
  pnp.reprojection_threshold = pnp_threshold_px(o, image.width);
  pnp.seed = o.seed;
  if (o.prior.enabled)
    pnp.admissible = [&](const Pose& T) { return camera_prior_violation(o.prior, T, &map.ground).empty(); };
  FocalSearchOptions focal;
  focal.pnp = pnp;
  MultiTileEstimate est;
  if (used.empty())  // given tiles, and the ground truth associates none with this image
    est.overall.reason = "no tile to match";
  else
    est = K ? estimate_pose_multi_tile(used, *K, pnp, o.final_solve)
            : estimate_pose_multi_tile_unknown_focal(used, image.width, image.height, focal, o.final_solve);
  out.times.pose_ms = ms_since(t0);
  out.pose = est.overall;
  std::vector<std::size_t> offset(used.size() + 1, 0);
  for (std::size_t i = 0; i < used.size(); ++i) {
    offset[i + 1] = offset[i] + used[i].pixels.size();
    out.matches_all.pixels.insert(out.matches_all.pixels.end(), used[i].pixels.begin(), used[i].pixels.end());
    out.matches_all.points.insert(out.matches_all.points.end(), used[i].points.begin(), used[i].points.end());
    const auto& conf = cand[used_tiles[i]].confidence;
    out.confidence.insert(out.confidence.end(), conf.begin(), conf.end());
    if (i < est.per_tile.size()) out.tiles[used_summary[i]].inliers = int(est.per_tile[i].inlier_count());
  }
  out.inlier.assign(out.matches_all.pixels.size(), 0);
  if (o.choice == PoseChoice::score && est.overall.ok()) {
    t0 = std::chrono::steady_clock::now();
    std::vector<TileEvidence> evidence;
    std::vector<GuidedTile> guided_tiles;
    for (int r : used_tiles) {
      if (!cand[r].evidence) continue;
      if (cand[r].output)
        guided_tiles.push_back({&*cand[r].output, &map.inputs[std::size_t(r)], &map.normalisations[std::size_t(r)],
                                cand[r].evidence->in_frustum});
      evidence.push_back(std::move(*cand[r].evidence));
    }
    // The intrinsics the hypotheses are solved with: the given ones, or with the focal
    // estimated the estimated one and the next best focal candidates of the search, so that
    // the score chooses the focal too.
    std::vector<Intrinsics> Ks{est.overall.K};
    if (!K) {
      std::vector<FocalCandidate> by_support = est.focal_candidates;
      std::stable_sort(by_support.begin(), by_support.end(),
                       [](const FocalCandidate& a, const FocalCandidate& b) { return a.inliers > b.inliers; });
      for (const FocalCandidate& fc : by_support) {
        if (int(Ks.size()) > o.focal_hypotheses) break;
        const bool distinct = std::all_of(Ks.begin(), Ks.end(),
                                          [&](const Intrinsics& k) { return std::abs(fc.focal - k.fx) > 0.05 * k.fx; });
        if (!distinct) continue;
        Intrinsics k = est.overall.K;
        k.fx = k.fy = fc.focal;
        Ks.push_back(k);
      }
    }
    const PatchGrid grid{c.patch_stride, c.grid_cols(), c.grid_rows()};
    auto score_with = [&](const Intrinsics& Kc) {
      return [&, K_net = crop.to_network(Kc)](const Pose& T, int inliers) {
        return score_pose(evidence, T, K_net, grid, o.score, inliers);
      };
    };
    for (const Intrinsics& Kc : Ks) {
      std::vector<PoseHypothesis> h =
          pose_hypotheses(est, used, used_tiles, out.matches_all, Kc, pnp, o.hypotheses, score_with(Kc));
      out.hypotheses.insert(out.hypotheses.end(), std::make_move_iterator(h.begin()), std::make_move_iterator(h.end()));
    }
    std::stable_sort(out.hypotheses.begin(), out.hypotheses.end(),
                     [](const PoseHypothesis& a, const PoseHypothesis& b) { return a.score.total > b.score.total; });
    const Intrinsics Ku = out.hypotheses.empty() ? est.overall.K : out.hypotheses.front().pose.K;
    const Intrinsics K_net = crop.to_network(Ku);
    out.score_margin = score_margin(out.hypotheses);
    // Guided re-matching refines the chosen pose; kept when it explains more matches than the
    // pose had inliers among the network's own.
    std::optional<GuidedResult> refined;
    if (o.guided.refine && !out.hypotheses.empty() && !guided_tiles.empty()) {
      GuidedResult g =
          guided_rematch(net, enc, guided_tiles, out.hypotheses.front().pose.T_cam_world, Ku, crop, pnp, o.guided);
      if (g.pose.ok() && g.pose.inlier_count() > out.hypotheses.front().pose.inlier_count()) refined = std::move(g);
    }
    out.times.pose_ms += ms_since(t0);
    if (refined) {
      // The guided matches join the matches; the pose's inliers index the joined list.
      const std::size_t base = out.matches_all.pixels.size();
      const TileMatches& gm = refined->matches;
      out.matches_all.pixels.insert(out.matches_all.pixels.end(), gm.pixels.begin(), gm.pixels.end());
      out.matches_all.points.insert(out.matches_all.points.end(), gm.points.begin(), gm.points.end());
      out.confidence.insert(out.confidence.end(), gm.quality.begin(), gm.quality.end());
      out.inlier.resize(out.matches_all.pixels.size(), 0);
      out.pose = refined->pose;
      for (auto& i : out.pose.inliers) i += std::uint32_t(base);
      for (auto i : out.pose.inliers) out.inlier[i] = 1;
      out.score = score_pose(evidence, out.pose.T_cam_world, K_net, grid, o.score, int(out.pose.inlier_count()));
      out.guided_rounds = refined->rounds;
    } else if (!out.hypotheses.empty()) {
      out.pose = out.hypotheses.front().pose;
      out.score = out.hypotheses.front().score;
      for (auto i : out.pose.inliers) out.inlier[i] = 1;
    } else {
      for (const MatchRef& r : est.overall_inliers) out.inlier[offset[r.tile] + r.match] = 1;
    }
  } else if (est.overall.ok()) {
    for (const MatchRef& r : est.overall_inliers) out.inlier[offset[r.tile] + r.match] = 1;
  }
  out.ok = out.pose.ok();
  Verdict v = o.choice == PoseChoice::score && !out.hypotheses.empty()
                  ? verdict_of_hypothesis(out.hypotheses.front(), out.score_margin, out.pose, image.width, o.verdict)
                  : verdict_of(out.pose, out.matches_all.pixels.size(), image.width, o.verdict);
  if (out.ok) {
    if (const std::string why = camera_prior_violation(o.prior, out.pose.T_cam_world, &map.ground); !why.empty())
      v = {"failed", "not a roadside camera: " + why};
  }
  if (out.ok && !K) {  // the estimated intrinsics pass the same check as given ones
    try {
      check_intrinsics(out.pose.K, image.width, image.height);
    } catch (const Error& e) {
      v = {"failed", std::string("estimated intrinsics: ") + e.what()};
    }
  }
  if (out.ok && !camera_inside_map(out.pose.centre, map, o.map_margin))
    v = {"failed",
         "the camera lies outside the map (more than " + std::to_string(int(o.map_margin)) + " m from every tile)"};
  out.verdict = v.label;
  out.verdict_reason = v.reason;
  out.times.total_ms = ms_since(t_start);
  if (o.after_stage) o.after_stage("pose");
  return out;
}

}  // namespace trafficloc::localize
