#pragma once
// A generated dataset shared by the training tests: the small preset's train intersection
// (and optionally its test intersection), written once per test process into a temp folder.
#include <cstddef>
#include <functional>
#include <string>

#include "trafficloc/model/config.hpp"
#include "trafficloc/nn/module.hpp"
#include "trafficloc/train/training_sample.hpp"

namespace trafficloc::test {

// Root of the dataset (generated on first use).
const std::string& small_dataset();
// A tiny network configuration that trains in seconds on a CPU.
model::ModelConfig tiny_config();
// The first tile of the train intersection with its best view, unaugmented: every loss term has
// pairs to work on.
train::TrainingSample best_view_sample(const model::ModelConfig& cfg);
// Central difference (f(w + h) - f(w - h)) / 2h of `objective` in entry `k` of the parameter
// `name` of `net`, which is left as it was. Throws if the parameter does not exist.
double central_difference(nn::Module& net, const std::string& name, std::size_t k, double h,
                          const std::function<double()>& objective);

}  // namespace trafficloc::test
