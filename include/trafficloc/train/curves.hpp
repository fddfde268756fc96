#pragma once
// The loss curves of a training run (its log.csv) as a PNG: each term relative to its first
// logged value, as a running mean over 500 steps, so that all fit one axis.
#include <string>

namespace trafficloc::train {

// Throws trafficloc::Error when the log cannot be read or has no rows, or the PNG not written.
void plot_training_curves(const std::string& log_csv, const std::string& png);

}  // namespace trafficloc::train
