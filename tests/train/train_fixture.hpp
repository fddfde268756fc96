#pragma once
// A generated dataset shared by the training tests: the small preset's train intersection
// (and optionally its test intersection), written once per test process into a temp folder.
#include <string>

#include "trafficloc/model/config.hpp"
#include "trafficloc/train/training_sample.hpp"

namespace trafficloc::test {

// Root of the dataset (generated on first use).
const std::string& small_dataset();
// A tiny network configuration that trains in seconds on a CPU.
model::ModelConfig tiny_config();
// The first tile of the train intersection with its best view, unaugmented: every loss term has
// pairs to work on.
train::TrainingSample best_view_sample(const model::ModelConfig& cfg);

}  // namespace trafficloc::test
