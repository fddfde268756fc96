#include "localize_options.hpp"

#include <cstdio>
#include <string>

namespace trafficloc::cli {

namespace {
std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

std::vector<OptionSpec> localize_option_specs() {
  const localize::LocalizeOptions d;
  return {
      integer_option("top-tiles", "tiles kept for the pose after ranking", std::to_string(d.top_tiles), 1),
      number_option("frustum-threshold", "in-frustum probability above which a group is matched",
                    number_text(d.frustum_threshold), 0, 1),
      integer_option("min-groups", "match at least this many groups per tile (the most probable)",
                     std::to_string(d.min_groups), 1),
      number_option("reprojection-threshold",
                    "PnP inlier threshold in pixels of the image (0: 1 % of its width, >= 3; at most 5 % of the width)",
                    number_text(d.reprojection_threshold), 0, 100),
      choice_option("sampling", "PnP-RANSAC samples: prosac (most confident matches first) or uniform",
                    d.prosac ? "prosac" : "uniform", {"prosac", "uniform"}),
      choice_option("final-solve", "final PnP on the inliers of the agreeing tiles or of all tiles",
                    d.final_solve == FinalSolve::agreeing_tiles ? "agreeing" : "all", {"agreeing", "all"}),
      choice_option("pose-choice",
                    "final pose: the hypothesis with the best dense score (score) or the multi-tile solve's (inliers)",
                    d.choice == localize::PoseChoice::score ? "score" : "inliers", {"score", "inliers"}),
      integer_option("hypotheses", "poses of distinct headings kept per solve (pose-choice score)",
                     std::to_string(d.hypotheses.max_hypotheses), 1, 64),
      number_option("frustum-weight", "weight of the in-frustum agreement in the pose score",
                    number_text(d.score.frustum_weight), 0, 100),
      integer_option("focal-hypotheses", "focal estimated: also solve with this many next best focal candidates",
                     std::to_string(d.focal_hypotheses), 0, 16),
      integer_option("patches-per-group", "fine matches per group from its best coarse patches",
                     std::to_string(d.patches_per_group), 1, 8),
      integer_option("ransac-seed", "seed of the PnP-RANSAC sampler (the same seed and input give the same pose)",
                     std::to_string(d.seed), 0),
      flag_option("no-guided", "do not refine the chosen pose by re-matching in windows at its projections"),
      flag_option("no-camera-prior", "accept any pose, not only an upright roadside camera's"),
      number_option("max-roll", "camera prior: largest roll from upright (deg)", number_text(d.prior.max_roll_deg), 0,
                    180),
      number_option("min-pitch", "camera prior: least downward pitch of the optical axis (deg)",
                    number_text(d.prior.min_pitch_deg), -90, 90),
      number_option("max-pitch", "camera prior: largest downward pitch (deg)", number_text(d.prior.max_pitch_deg), -90,
                    90),
      number_option("min-height", "camera prior: least height above the map's ground (m)",
                    number_text(d.prior.min_height), -1000, 1000),
      number_option("max-height", "camera prior: largest height above the map's ground (m)",
                    number_text(d.prior.max_height), -1000, 1000)};
}

localize::LocalizeOptions localize_options_from(const ArgParser& p) {
  localize::LocalizeOptions o;
  o.top_tiles = p.get_int("top-tiles");
  o.frustum_threshold = float(p.get_double("frustum-threshold"));
  o.min_groups = p.get_int("min-groups");
  o.reprojection_threshold = p.get_double("reprojection-threshold");
  o.prosac = p.get("sampling") == "prosac";
  o.final_solve = p.get("final-solve") == "agreeing" ? FinalSolve::agreeing_tiles : FinalSolve::all_tiles;
  o.choice = p.get("pose-choice") == "score" ? localize::PoseChoice::score : localize::PoseChoice::inliers;
  o.hypotheses.max_hypotheses = p.get_int("hypotheses");
  o.score.frustum_weight = p.get_double("frustum-weight");
  o.guided.refine = !p.has("no-guided");
  o.seed = std::uint64_t(p.get_int("ransac-seed"));
  o.focal_hypotheses = p.get_int("focal-hypotheses");
  o.patches_per_group = p.get_int("patches-per-group");
  o.prior.enabled = !p.has("no-camera-prior");
  o.prior.max_roll_deg = p.get_double("max-roll");
  o.prior.min_pitch_deg = p.get_double("min-pitch");
  o.prior.max_pitch_deg = p.get_double("max-pitch");
  o.prior.min_height = p.get_double("min-height");
  o.prior.max_height = p.get_double("max-height");
  if (o.prior.min_pitch_deg > o.prior.max_pitch_deg)
    throw UsageError("--min-pitch " + p.get("min-pitch") + " is above --max-pitch " + p.get("max-pitch"));
  if (o.prior.min_height > o.prior.max_height)
    throw UsageError("--min-height " + p.get("min-height") + " is above --max-height " + p.get("max-height"));
  return o;
}

OptionSpec prior_option() {
  return {"prior", "x,y[,radius]: only tiles within radius (default 50) metres of x,y", true, ""};
}

void read_prior_option(const ArgParser& p, localize::MapOptions& options) {
  if (!p.has("prior")) return;
  const std::vector<double> v = number_list_value(p.get("prior"), "prior");
  if (v.size() < 2 || v.size() > 3 || (v.size() == 3 && v[2] <= 0))
    throw UsageError("--prior expects x,y or x,y,radius (radius > 0), got '" + p.get("prior") + "'");
  options.prior = Eigen::Vector2d(v[0], v[1]);
  if (v.size() == 3) options.prior_radius = v[2];
}

std::vector<OptionSpec> with_options(std::vector<OptionSpec> base, const std::vector<OptionSpec>& extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  return base;
}

}  // namespace trafficloc::cli
