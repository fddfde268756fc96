#pragma once
// The paper's evaluation (Table 1) of the localization path over a dataset split: every image
// localized without ground truth, then compared with its ground-truth pose.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/localize/pose_floor.hpp"
#include "trafficloc/pose/metrics.hpp"

namespace trafficloc::localize {

struct ImageResult;

struct EvalOptions {
  std::string data;
  std::string split;     // T1-T7, T1-T7_hard, T10, val (held-out train images) or any other split of the index
  bool gt_focal = true;  // false: the focal is estimated
  int every = 1;         // every K-th image of the split
  int validation_every_groups = 8;  // "val": train images whose capture group is a multiple of this
  // Evaluate the intersections that exist when some of the split's are missing from the dataset
  // (a partly generated one); they are listed in EvalResult::missing. false: missing ones throw.
  bool allow_missing = false;
  // false: tiles ranked by the network (what a user meets); true: each image against the tiles
  // the ground truth associates with it (the paper's protocol; needs the dataset's tiles[]).
  bool gt_tiles = false;
  LocalizeOptions localize;
  std::function<void(int done, int total)> progress;
  // Called after each image with its result, the localization and the inputs (for pictures).
  std::function<void(const ImageResult&, const Localization&, const RgbImage& image, const PointCloud& map)> on_image;
};

// One pose hypothesis of an image against its ground truth (PoseChoice::score).
struct HypothesisResult {
  std::string source;
  int inliers = 0;
  PoseScore score;
  CameraAttitude attitude;
  double height = 0;  // above the map's ground under the camera (NaN outside the map)
  PoseErrors errors;
  bool registered = false;  // within the recall thresholds
};

struct ImageResult {
  std::string intersection;
  int image = 0;                     // index in the intersection record
  std::optional<PoseErrors> errors;  // nullopt: no pose
  std::string verdict;
  int inliers = 0, matches = 0;
  std::vector<int> tiles;  // the tiles used
  double focal = 0, focal_gt = 0;
  double camera_height_m = 0, camera_pitch_deg = 0;  // of the ground-truth camera
  StageTimes times;
  PoseScore score;                           // of the chosen pose
  double score_margin = 0;                   // Localization::score_margin
  int guided_rounds = 0;
  std::vector<HypothesisResult> hypotheses;  // best score first; [0] is the chosen pose
  PoseFloor floor;                           // what the matches allow at best (pose_floor.hpp)
};

struct VerdictQuality {
  // A real failure: no pose, RRE > 10 deg or RTE > 5 m. Flagged: verdict != ok.
  int real_failures = 0, flagged = 0, flagged_failures = 0;
  double precision() const { return flagged ? double(flagged_failures) / flagged : 1.0; }
  double recall() const { return real_failures ? double(flagged_failures) / real_failures : 1.0; }
};

struct EvalResult {
  SplitSummary summary;
  std::vector<ImageResult> images;
  VerdictQuality verdict;
  double mean_runtime_ms = 0;
  std::vector<std::string> missing;  // intersections of the split absent from the dataset (allow_missing)
  // Images with a registered pose among their hypotheses (the oracle: what a perfect choice
  // among them would register).
  int oracle_registered = 0;
};

// The intersections and image indices of a split (any split name the dataset lists; "val" is
// the held-out images of the train intersections). A split's images are those whose `split` is
// io::capture_split_of(split). Throws trafficloc::Error, naming the split, when the dataset does
// not list it, none of its intersections has such an image, or (unless allow_missing) one of its
// intersections is missing from the dataset; `missing` (when given) receives those names.
std::vector<std::pair<std::string, std::vector<std::size_t>>> split_images(const std::string& data,
                                                                           const std::string& split, int every,
                                                                           int validation_every_groups = 8,
                                                                           bool allow_missing = false,
                                                                           std::vector<std::string>* missing = nullptr);

// The splits `eval --split requested` evaluates: {requested} for a named split; for "all" every
// split the dataset lists except "train", in name order (a generated dataset: T1-T7,
// T1-T7_hard, T10). Throws trafficloc::Error when "all" finds none.
std::vector<std::string> evaluation_splits_of(const std::string& data, const std::string& requested);

EvalResult evaluate(const model::TrafficLocNet& net, const EvalOptions& options);

// Which cameras register: the summary of each camera height and pitch of each split (images,
// RR, images without a pose, medians), as a markdown table.
struct CameraGroup {
  double height_m = 0, pitch_deg = 0;
  SplitSummary summary;  // summary.split: the split's name
};
std::vector<CameraGroup> camera_groups(const std::vector<EvalResult>& results, const RecallThresholds& thresholds = {});
std::string camera_groups_markdown(const std::vector<CameraGroup>& groups);

// A split's back-end against its floor (pose_floor.hpp): the matches that are right, the share
// of the final inliers that are right, and the summary of the floor poses (an image with fewer
// than 6 right matches has no floor pose and counts as not registered).
struct FloorSummary {
  int median_right_matches = 0;
  double right_share_of_inliers = 0;  // over all images' inliers together
  SplitSummary floor;
};
FloorSummary summarise_floor(const EvalResult& result);
std::string pose_floor_markdown(const std::vector<FloorSummary>& floors);

// Per-image CSV and a CDF plot (RRE and RTE) of one or more splits.
void write_image_csv(const std::string& path, const std::vector<ImageResult>& images);
// One row per hypothesis of every image: its source, inliers, score terms and errors.
void write_hypotheses_csv(const std::string& path, const std::vector<ImageResult>& images);
void write_cdf_plot(const std::string& path, const std::vector<EvalResult>& results);

}  // namespace trafficloc::localize
