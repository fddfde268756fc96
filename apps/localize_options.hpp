#pragma once
// The localization settings a user may change, shared by localize, eval and profile: one list
// of options, one reader, so the commands cannot drift apart.
#include <vector>

#include "args.hpp"
#include "trafficloc/localize/localizer.hpp"

namespace trafficloc::cli {

// --top-tiles, --frustum-threshold, --min-groups, --reprojection-threshold, --sampling,
// --final-solve, the pose choice and the camera prior, with LocalizeOptions' defaults.
std::vector<OptionSpec> localize_option_specs();

localize::LocalizeOptions localize_options_from(const ArgParser& p);

// --prior x,y[,radius]: the map tiles to keep (MapOptions::prior and prior_radius); nothing
// when not given. Throws UsageError for a malformed value.
OptionSpec prior_option();
void read_prior_option(const ArgParser& p, localize::MapOptions& options);

// `base` followed by `extra`.
std::vector<OptionSpec> with_options(std::vector<OptionSpec> base, const std::vector<OptionSpec>& extra);

}  // namespace trafficloc::cli
