#pragma once
// The user pipeline without ground truth: one camera image and a map in, the camera pose out.
// The map is cut into 50 m tiles (stride 25 m), each sampled and grouped as in training; the
// image is encoded once and matched against every tile; tiles are ranked by the network's own
// outputs (in-frustum probabilities times match similarities); each kept tile's groups give
// coarse (window soft-argmax) then fine (soft-argmax in a w x w window) pixels; PnP-RANSAC runs
// per tile and once more on the union of their inliers. With hypothesis scoring (the default),
// the best poses of distinct headings of every tile and of all matches together, each refined
// on all the matches, compete on a dense score from the network's outputs (pose_score.hpp);
// every hypothesis must satisfy the roadside camera prior (camera_prior.hpp); the winner is
// refined by guided re-matching (guided_matching.hpp). docs/pose_backend.md has the whole path.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/ground_height.hpp"
#include "trafficloc/geometry/point_cloud.hpp"
#include "trafficloc/geometry/tiling.hpp"
#include "trafficloc/io/image.hpp"
#include "trafficloc/localize/guided_matching.hpp"
#include "trafficloc/localize/hypotheses.hpp"
#include "trafficloc/localize/pose_score.hpp"
#include "trafficloc/model/trafficloc_net.hpp"
#include "trafficloc/pose/camera_prior.hpp"
#include "trafficloc/pose/multi_tile.hpp"
#include "trafficloc/pose/pnp_ransac.hpp"
#include "trafficloc/pose/pose_hypotheses.hpp"

namespace trafficloc::localize {

// A map cut into tiles, each sampled and grouped once (reused for every image of that map).
struct PreparedMap {
  std::vector<Tile> tiles;
  std::vector<model::TileInput> inputs;
  std::vector<TileNormalisation> normalisations;
  GroundHeight ground;  // of the whole map: the camera prior's height above the ground
};

struct MapOptions {
  TilingOptions tiling;
  // Only tiles whose centre lies within `radius` metres (xy) of `prior` (when given).
  std::optional<Eigen::Vector2d> prior;
  double prior_radius = 50;
  std::uint64_t seed = 1;
};

// Throws trafficloc::Error for an empty or non-finite map or one with no tile of enough points.
PreparedMap prepare_map(const model::ModelConfig& config, const PointCloud& map, const MapOptions& options = {});

// When a pose is ok, uncertain or failed. The share of the matches that are inliers and their
// median reprojection error (relative to the image width, so it holds at any resolution) both
// count: an inlier threshold made large lets every match in, and such a pose is wrong.
struct VerdictThresholds {
  int ok_inliers = 30;
  double ok_inlier_share = 0.25;
  int uncertain_inliers = 12;
  double ok_median_reprojection = 0.006;         // of the image width (3.1 px at 512)
  double uncertain_median_reprojection = 0.012;  // above: failed
  // PoseChoice::score, where the hypotheses' evidence decides (guided re-matching's inliers
  // gather near any pose and do not count). Chosen for the shipped model on val and on unseen
  // scenes (docs/accuracy.md): a better matcher widens the margins of right poses.
  double ok_score_margin = 3.0;          // over the best other camera pose (Localization::score_margin)
  double ok_similarity_per_group = 0.3;  // coarse probability per group the pose puts in the image
  int ok_network_inliers = 8;            // inliers among the network's own matches
  double failed_score_margin = 0.5;      // below: another pose explains the evidence as well
};

// How the final pose is chosen among the hypotheses.
enum class PoseChoice {
  inliers,  // the multi-tile solve's pose: the most inliers (the paper)
  score,    // the hypothesis with the best dense score (pose_score.hpp)
};

struct LocalizeOptions {
  int top_tiles = 3;               // tiles kept after ranking
  float frustum_threshold = 0.5f;  // groups with in-frustum probability above this are matched...
  int min_groups = 20;             // ...or the most probable min_groups when fewer pass
  int coarse_radius = 2;           // window soft-argmax radius on the coarse map (patches)
  // Keep only mutual nearest neighbours: a group whose best patch has it as its best group
  // (among the groups kept by the in-frustum test).
  bool mutual_check = true;
  // Inlier threshold in pixels of the input image; <= 0: 1 % of the image width (at least 3).
  // At most kMaxReprojectionShare of the width: larger ones let almost any match in.
  double reprojection_threshold = 0;
  // PnP sampling ordered by the match confidences (PROSAC) instead of uniform. Off: on val it
  // registered fewer images (25.0 % against 30.0 %, docs/accuracy.md); the confidences do not
  // rank correct matches first well enough.
  bool prosac = false;
  // The final solve on the inliers of the tiles that agree with the leading one (val: 33.6 %
  // against 30.0 % with every tile's inliers), or of all tiles (the paper).
  FinalSolve final_solve = FinalSolve::agreeing_tiles;
  VerdictThresholds verdict;
  // When set, these tiles (indices into PreparedMap::tiles) are used instead of the top-ranked
  // ones: the paper's protocol, which tests an image against the tiles its ground truth
  // associates with it (eval --tiles gt). Unset: ranking, what a user meets.
  std::optional<std::vector<int>> given_tiles;
  // A camera centre farther than this (m) outside the tiles' boxes is not in the map: failed.
  double map_margin = 25;
  CameraPrior prior;  // enabled by default; prior.enabled = false switches it off
  PoseChoice choice = PoseChoice::score;
  HypothesisOptions hypotheses;  // per solve (each used tile, all matches together)
  // Focal estimated: hypotheses are also solved with this many of the next best focal
  // candidates of the search (at least 5 % apart), and the score chooses among all of them.
  int focal_hypotheses = 2;
  // Fine matches per group from its best coarse patches (1: the best only). More right matches
  // reach the hypotheses, at a lower inlier ratio.
  int patches_per_group = 1;
  PoseScoreOptions score;
  // Guided re-matching of the chosen pose (PoseChoice::score): kept when it has more inliers.
  GuidedOptions guided;
  std::uint64_t seed = 1;
  // Called after each stage ("image encoder", "tiles", "pose") with the device work finished:
  // benchmarks read the memory of each stage there. Empty: nothing is called.
  std::function<void(const char* stage)> after_stage;
};

inline constexpr double kMaxReprojectionShare = 0.05;  // of the image width

struct TileMatchSummary {
  int tile = 0;          // index into PreparedMap::tiles
  double score = 0;      // ranking score
  int groups = 0;        // groups matched
  bool used = false;     // among the top tiles
  int inliers = 0;       // of its own PnP solve (used tiles)
};

struct StageTimes {
  double image_encoder_ms = 0, tiles_ms = 0, pose_ms = 0, total_ms = 0;
};

struct Localization {
  bool ok = false;
  PoseEstimate pose;                   // T_cam_world, inliers, reprojection, K (focal)
  std::vector<TileMatchSummary> tiles;  // every tile, ranked best first
  TileMatches matches_all;             // the used tiles' matches, concatenated (pixels of the input image)
  std::vector<std::uint8_t> inlier;    // per entry of matches_all: inlier of the final solve
  std::vector<float> confidence;       // per entry of matches_all
  std::string verdict;                 // ok | uncertain | failed
  std::string verdict_reason;          // why it is not ok (empty when ok)
  std::vector<PoseHypothesis> hypotheses;  // PoseChoice::score: every candidate, best score first
  PoseScore score;                         // of the chosen pose (PoseChoice::score)
  int guided_rounds = 0;                   // guided re-matching rounds that added inliers to it
  // The chosen hypothesis's score minus that of the best one more than 10 deg or 5 m from it
  // (its own score when there is none).
  double score_margin = 0;
  StageTimes times;
};

// K: the input image's intrinsics, or nullopt to estimate the focal. The image may have any
// size down to a quarter of the network's input per side: it is centre-cropped to the
// network's aspect ratio and resized. Throws trafficloc::Error for a smaller image, bad
// intrinsics or a reprojection threshold above kMaxReprojectionShare of the width.
Localization localize(const model::TrafficLocNet& net, const RgbImage& image, const std::optional<Intrinsics>& K,
                      const PreparedMap& map, const LocalizeOptions& options = {});

// Throws trafficloc::Error (one line) for intrinsics that are not finite and positive, belong
// to another image size or put the principal point outside the image.
void check_intrinsics(const Intrinsics& K, int width, int height);

// The PnP inlier threshold (pixels) for an image `width` pixels wide: the option, or 1 % of the
// width and at least 3 px.
double pnp_threshold_px(const LocalizeOptions& options, int width);

// The camera centre lies within `margin` metres of one of the map's tiles (boxes).
bool camera_inside_map(const Eigen::Vector3d& centre, const PreparedMap& map, double margin);

struct Verdict {
  std::string label;   // ok | uncertain | failed
  std::string reason;  // empty when ok
};
// ok / uncertain / failed from the final solve's inliers, their share of the matches and their
// median reprojection error (image_width: the pixels' image).
Verdict verdict_of(const PoseEstimate& pose, std::size_t matches, int image_width,
                   const VerdictThresholds& thresholds = {});
// PoseChoice::score: from the chosen hypothesis (before guided re-matching), its score margin
// and the final pose's median reprojection error.
Verdict verdict_of_hypothesis(const PoseHypothesis& chosen, double score_margin, const PoseEstimate& final_pose,
                              int image_width, const VerdictThresholds& thresholds = {});

}  // namespace trafficloc::localize
