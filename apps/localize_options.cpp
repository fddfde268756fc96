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
                    d.final_solve == FinalSolve::agreeing_tiles ? "agreeing" : "all", {"agreeing", "all"})};
}

localize::LocalizeOptions localize_options_from(const ArgParser& p) {
  localize::LocalizeOptions o;
  o.top_tiles = p.get_int("top-tiles");
  o.frustum_threshold = float(p.get_double("frustum-threshold"));
  o.min_groups = p.get_int("min-groups");
  o.reprojection_threshold = p.get_double("reprojection-threshold");
  o.prosac = p.get("sampling") == "prosac";
  o.final_solve = p.get("final-solve") == "agreeing" ? FinalSolve::agreeing_tiles : FinalSolve::all_tiles;
  return o;
}

std::vector<OptionSpec> with_options(std::vector<OptionSpec> base, const std::vector<OptionSpec>& extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  return base;
}

}  // namespace trafficloc::cli
