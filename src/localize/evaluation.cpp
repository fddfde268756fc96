#include "trafficloc/localize/evaluation.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "trafficloc/core/error.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/pose/results_table.hpp"

namespace trafficloc::localize {

namespace fs = std::filesystem;

std::vector<std::pair<std::string, std::vector<std::size_t>>> split_images(const std::string& data,
                                                                           const std::string& split, int every,
                                                                           int validation_every_groups,
                                                                           bool allow_missing,
                                                                           std::vector<std::string>* missing) {
  TL_CHECK(every >= 1, "eval: --every must be positive");
  io::Dataset ds(data);
  const bool val = split == "val";
  const auto it = ds.index().splits.find(val ? "train" : split);
  TL_CHECK(it != ds.index().splits.end(), "eval: the dataset has no split '"
                                              << split << "'"
                                              << (val ? " (val is the held-out images of the train split)" : ""));
  const std::string capture = val ? "train" : io::capture_split_of(split);
  std::vector<std::pair<std::string, std::vector<std::size_t>>> out;
  std::set<std::string> present;  // the split values of the intersections' images, for the error
  int records = 0;
  std::vector<std::string> absent;
  for (const std::string& name : it->second) {
    if (!fs::exists(fs::path(ds.folder(name)) / "intersection.json")) {  // not generated, or removed
      absent.push_back(name);
      continue;
    }
    const io::IntersectionRecord rec = ds.intersection(name);
    ++records;
    for (const io::ImageRecord& im : rec.images) present.insert(im.split);
    std::vector<std::size_t> chosen;
    for (std::size_t i : io::images_of_split(rec, capture)) {
      if (val && rec.images[i].capture_group % validation_every_groups != 0) continue;
      chosen.push_back(i);
    }
    std::vector<std::size_t> kept;
    for (std::size_t k = 0; k < chosen.size(); k += std::size_t(every)) kept.push_back(chosen[k]);
    if (!kept.empty()) out.push_back({name, kept});
  }
  TL_CHECK(records > 0, "eval: split '" << split << "' of " << data << " has no generated images");
  if (!absent.empty()) {
    std::string names;
    for (const std::string& n : absent) names += (names.empty() ? "" : ", ") + n;
    TL_CHECK(allow_missing,
             "eval: " << absent.size() << " of the " << it->second.size() << " intersections of split '" << split
                      << "' are missing from " << data << " (" << names
                      << "): generate them (trafficloc synth --resume) or pass --allow-missing to evaluate the rest");
    if (missing) *missing = absent;
  }
  if (out.empty()) {
    std::string values;
    for (const std::string& v : present) values += (values.empty() ? "" : ", ") + v;
    TL_CHECK(!val || present.count(capture) == 0,
             "eval: split 'val' of " << data
                                     << " has no held-out image (train images whose capture_group is a multiple of "
                                     << validation_every_groups << ")");
    TL_CHECK(false, "eval: split '" << split << "' of " << data
                                    << " has no images: none of its intersections has an image"
                                    << " whose split is '" << capture << "' (their images' split values: "
                                    << (values.empty() ? "none, they have no images" : values) << ")");
  }
  return out;
}

std::vector<std::string> evaluation_splits_of(const std::string& data, const std::string& requested) {
  TL_CHECK(!requested.empty(), "eval: empty split name");
  if (requested != "all") return {requested};
  const io::Dataset ds(data);
  std::vector<std::string> out;
  for (const auto& [name, intersections] : ds.index().splits)
    if (name != "train") out.push_back(name);
  TL_CHECK(!out.empty(), "eval: " << data << " has no split besides train to evaluate");
  return out;
}

EvalResult evaluate(const model::TrafficLocNet& net, const EvalOptions& o) {
  io::Dataset ds(o.data);
  EvalResult r;
  const auto work = split_images(o.data, o.split, o.every, o.validation_every_groups, o.allow_missing, &r.missing);
  int total = 0, done = 0;
  for (const auto& w : work) total += int(w.second.size());
  std::vector<std::optional<PoseErrors>> errors;
  double runtime = 0;
  for (const auto& [name, images] : work) {
    const io::IntersectionRecord rec = ds.intersection(name);
    const PointCloud map = ds.map(rec);
    const PreparedMap prepared = prepare_map(net.config, map);
    // The ground-truth association of each image with the prepared map's tiles (--tiles gt).
    std::map<std::size_t, std::vector<int>> gt_tiles_of;
    if (o.gt_tiles) {
      TL_CHECK(!rec.tiles.empty(),
               "eval --tiles gt: " << name << " lists no tiles with their images (tiles[] of intersection.json)");
      for (const io::TileRecord& tr : rec.tiles) {
        const Tile* t = find_tile(prepared.tiles, tr.min_corner);
        if (!t) continue;
        for (int im : tr.images) gt_tiles_of[std::size_t(im)].push_back(int(t - prepared.tiles.data()));
      }
    }
    for (std::size_t i : images) {
      const io::ImageRecord& ir = rec.images[i];
      const RgbImage image = ds.image(rec, i);
      LocalizeOptions lo = o.localize;
      if (o.gt_tiles) lo.given_tiles = gt_tiles_of[i];  // none: no tile, no pose
      const Localization loc =
          localize(net, image, o.gt_focal ? std::optional<Intrinsics>(ir.K) : std::nullopt, prepared, lo);
      ImageResult ires;
      ires.intersection = name;
      ires.image = int(i);
      if (loc.ok) ires.errors = pose_errors(ir.T_cam_world, loc.pose.T_cam_world);
      ires.score = loc.score;
      ires.score_margin = loc.score_margin;
      ires.guided_rounds = loc.guided_rounds;
      const RecallThresholds recall;
      bool any_registered = false;
      for (const PoseHypothesis& h : loc.hypotheses) {
        const auto ground = prepared.ground.at(h.pose.centre.x(), h.pose.centre.y());
        HypothesisResult hr{h.source,
                            int(h.pose.inlier_count()),
                            h.score,
                            camera_attitude(h.pose.T_cam_world),
                            ground ? h.pose.centre.z() - *ground : std::nan(""),
                            pose_errors(ir.T_cam_world, h.pose.T_cam_world)};
        hr.registered = hr.errors.rre_euler_deg <= recall.max_rre_deg && hr.errors.rte_m <= recall.max_rte_m;
        any_registered = any_registered || hr.registered;
        ires.hypotheses.push_back(std::move(hr));
      }
      if (loc.hypotheses.empty() && ires.errors)
        any_registered = ires.errors->rre_euler_deg <= recall.max_rre_deg && ires.errors->rte_m <= recall.max_rte_m;
      r.oracle_registered += any_registered;
      ires.floor = pose_floor(loc, ir.T_cam_world, ir.K, pnp_threshold_px(lo, image.width));
      ires.verdict = loc.verdict;
      ires.inliers = int(loc.pose.inlier_count());
      ires.matches = int(loc.matches_all.pixels.size());
      for (const auto& t : loc.tiles)
        if (t.used) ires.tiles.push_back(t.tile);
      ires.focal = loc.pose.focal;
      ires.focal_gt = ir.K.fx;
      ires.camera_height_m = ir.height;
      ires.camera_pitch_deg = ir.pitch_deg;
      ires.times = loc.times;
      runtime += loc.times.total_ms;
      const bool failure = !ires.errors || ires.errors->rre_euler_deg > 10 || ires.errors->rte_m > 5;
      const bool flagged = loc.verdict != "ok";
      r.verdict.real_failures += failure;
      r.verdict.flagged += flagged;
      r.verdict.flagged_failures += failure && flagged;
      errors.push_back(ires.errors);
      if (o.on_image) o.on_image(ires, loc, image, map);
      r.images.push_back(std::move(ires));
      if (o.progress) o.progress(++done, total);
    }
  }
  r.summary = summarise_split(o.split, errors);
  r.mean_runtime_ms = runtime / std::max<std::size_t>(1, r.images.size());
  return r;
}

std::vector<CameraGroup> camera_groups(const std::vector<EvalResult>& results, const RecallThresholds& thresholds) {
  std::vector<CameraGroup> out;
  for (const EvalResult& r : results) {
    // Keyed to 0.01 m / 0.01 deg: the protocol's heights and pitches, or a foreign dataset's.
    std::map<std::pair<long, long>, std::vector<std::optional<PoseErrors>>> by_camera;
    for (const ImageResult& im : r.images)
      by_camera[{std::lround(im.camera_height_m * 100), std::lround(im.camera_pitch_deg * 100)}].push_back(im.errors);
    for (const auto& [key, errors] : by_camera)
      out.push_back({double(key.first) / 100, double(key.second) / 100, summarise_split(r.summary.split, errors, thresholds)});
  }
  return out;
}

std::string camera_groups_markdown(const std::vector<CameraGroup>& groups) {
  std::ostringstream md;
  md << "| split | camera height (m) | pitch (deg) | images | RR (%) | no pose | median RRE euler (deg) | median RTE (m) |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const CameraGroup& g : groups) {
    const SplitSummary& s = g.summary;
    md << "| " << s.split << " | " << format_fixed(g.height_m, 2) << " | " << format_fixed(g.pitch_deg, 1) << " | "
       << s.images << " | " << format_fixed(100 * s.registration_recall, 1) << " | " << s.failures << " | "
       << format_fixed(s.rre_euler_deg.median, 2) << " | " << format_fixed(s.rte_m.median, 2) << " |\n";
  }
  return md.str();
}

FloorSummary summarise_floor(const EvalResult& r) {
  std::vector<std::optional<PoseErrors>> floors;
  std::vector<int> right;
  long right_inliers = 0, inliers = 0;
  for (const ImageResult& im : r.images) {
    floors.push_back(im.floor.floor);
    right.push_back(im.floor.right_matches);
    right_inliers += im.floor.right_inliers;
    inliers += im.floor.inliers;
  }
  FloorSummary out;
  out.floor = summarise_split(r.summary.split, floors);
  if (!right.empty()) {
    std::nth_element(right.begin(), right.begin() + std::ptrdiff_t(right.size() / 2), right.end());
    out.median_right_matches = right[right.size() / 2];
  }
  out.right_share_of_inliers = inliers ? double(right_inliers) / double(inliers) : 0.0;
  return out;
}

std::string pose_floor_markdown(const std::vector<FloorSummary>& floors) {
  std::ostringstream md;
  md << "| split | images | median right matches | right share of the inliers (%) | floor RR (%) | floor median RRE "
        "euler (deg) | floor median RTE (m) |\n|---|---:|---:|---:|---:|---:|---:|\n";
  for (const FloorSummary& f : floors) {
    const SplitSummary& s = f.floor;
    md << "| " << s.split << " | " << s.images << " | " << f.median_right_matches << " | "
       << format_fixed(100 * f.right_share_of_inliers, 1) << " | " << format_fixed(100 * s.registration_recall, 1)
       << " | " << format_fixed(s.rre_euler_deg.median, 2) << " | " << format_fixed(s.rte_m.median, 2) << " |\n";
  }
  return md.str();
}

namespace {
// The header line and the rows `write_rows` writes, to a CSV file; throws when it cannot.
template <typename Rows>
void write_csv(const std::string& path, const char* header, Rows&& write_rows) {
  std::ofstream f(path);
  TL_CHECK(f, "cannot write " << path);
  f << header << '\n';
  write_rows(f);
  TL_CHECK(f.good(), "cannot write " << path);
}
}  // namespace

void write_image_csv(const std::string& path, const std::vector<ImageResult>& images) {
  const char* header =
      "intersection,image,ok,rre_euler_deg,rre_geodesic_deg,rte_m,centre_error_m,verdict,inliers,matches,tiles,"
      "focal,focal_gt,image_encoder_ms,tiles_ms,pose_ms,total_ms,camera_height_m,camera_pitch_deg,"
      "score,similarity,score_margin,guided_rounds,right_matches,right_inliers,floor_rre_euler_deg,floor_rte_m";
  write_csv(path, header, [&](std::ofstream& f) {
    for (const ImageResult& r : images) {
      f << r.intersection << ',' << r.image << ',' << (r.errors ? 1 : 0) << ',';
      if (r.errors)
        f << r.errors->rre_euler_deg << ',' << r.errors->rre_geodesic_deg << ',' << r.errors->rte_m << ','
          << r.errors->centre_error_m << ',';
      else
        f << ",,,,";
      f << r.verdict << ',' << r.inliers << ',' << r.matches << ',';
      for (std::size_t i = 0; i < r.tiles.size(); ++i) f << (i ? " " : "") << r.tiles[i];
      f << ',' << r.focal << ',' << r.focal_gt << ',' << r.times.image_encoder_ms << ',' << r.times.tiles_ms << ','
        << r.times.pose_ms << ',' << r.times.total_ms << ',' << r.camera_height_m << ',' << r.camera_pitch_deg << ','
        << r.score.total << ',' << r.score.similarity << ',' << r.score_margin << ',' << r.guided_rounds << ','
        << r.floor.right_matches << ',' << r.floor.right_inliers << ',';
      if (r.floor.floor)
        f << r.floor.floor->rre_euler_deg << ',' << r.floor.floor->rte_m << '\n';
      else
        f << ",\n";
    }
  });
}

void write_hypotheses_csv(const std::string& path, const std::vector<ImageResult>& images) {
  const char* header =
      "intersection,image,rank,source,inliers,score,similarity,weighted_similarity,frustum,coverage,"
      "groups_in_image,heading_deg,roll_deg,pitch_deg,height_m,rre_euler_deg,rte_m,registered";
  write_csv(path, header, [&](std::ofstream& f) {
    for (const ImageResult& r : images)
      for (std::size_t k = 0; k < r.hypotheses.size(); ++k) {
        const HypothesisResult& h = r.hypotheses[k];
        f << r.intersection << ',' << r.image << ',' << k << ',' << h.source << ',' << h.inliers << ',' << h.score.total
          << ',' << h.score.similarity << ',' << h.score.weighted_similarity << ',' << h.score.frustum << ','
          << h.score.coverage << ',' << h.score.groups_in_image << ',' << h.attitude.heading_deg << ','
          << h.attitude.roll_deg << ',' << h.attitude.pitch_deg << ',' << h.height << ',' << h.errors.rre_euler_deg
          << ',' << h.errors.rte_m << ',' << (h.registered ? 1 : 0) << '\n';
      }
  });
}

void write_cdf_plot(const std::string& path, const std::vector<EvalResult>& results) {
  // Two panels: fraction of images with RRE (geodesic, deg) <= x over [0, 20] and RTE (m) <= x over [0, 10].
  const int pw = 420, ph = 300, margin = 46;
  cv::Mat img(ph + 2 * margin, 2 * (pw + 2 * margin), CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar colours[] = {{200, 60, 30},  {30, 120, 220}, {40, 160, 60},
                                {150, 60, 180}, {90, 90, 90},   {0, 160, 160}};
  for (int panel = 0; panel < 2; ++panel) {
    const int x0 = panel * (pw + 2 * margin) + margin, y0 = margin;
    const double xmax = panel == 0 ? 20.0 : 10.0;
    cv::rectangle(img, cv::Rect(x0, y0, pw, ph), cv::Scalar(0, 0, 0), 1);
    for (int g = 1; g < 4; ++g) {
      cv::line(img, {x0 + g * pw / 4, y0}, {x0 + g * pw / 4, y0 + ph}, cv::Scalar(225, 225, 225), 1);
      cv::line(img, {x0, y0 + g * ph / 4}, {x0 + pw, y0 + g * ph / 4}, cv::Scalar(225, 225, 225), 1);
    }
    cv::putText(img, panel == 0 ? "RRE (geodesic, deg)" : "RTE (m)", {x0 + pw / 2 - 70, y0 + ph + 36},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (int g = 0; g <= 4; ++g) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%g", xmax * g / 4);
      cv::putText(img, buf, {x0 + g * pw / 4 - 8, y0 + ph + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                  cv::LINE_AA);
      std::snprintf(buf, sizeof buf, "%d%%", 25 * g);
      cv::putText(img, buf, {x0 - 40, y0 + ph - g * ph / 4 + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                  cv::LINE_AA);
    }
    for (std::size_t s = 0; s < results.size(); ++s) {
      std::vector<double> v;
      for (const ImageResult& r : results[s].images)
        v.push_back(r.errors ? (panel == 0 ? r.errors->rre_geodesic_deg : r.errors->rte_m) : 1e9);
      std::sort(v.begin(), v.end());
      std::vector<cv::Point> pts;
      for (int px = 0; px <= pw; ++px) {
        const double x = xmax * px / pw;
        const double frac =
            double(std::upper_bound(v.begin(), v.end(), x) - v.begin()) / std::max<std::size_t>(1, v.size());
        pts.push_back({x0 + px, y0 + ph - int(std::lround(frac * ph))});
      }
      const cv::Scalar col = colours[s % 6];
      cv::polylines(img, pts, false, col, 2, cv::LINE_AA);
      if (panel == 0)
        cv::putText(img, results[s].summary.split, {x0 + pw - 110, y0 + ph - 12 - 18 * int(s)},
                    cv::FONT_HERSHEY_SIMPLEX, 0.5, col, 1, cv::LINE_AA);
    }
  }
  RgbImage out(img.cols, img.rows);
  std::copy(img.data, img.data + out.rgb.size(), out.rgb.begin());
  write_png(path, out);
}

}  // namespace trafficloc::localize
