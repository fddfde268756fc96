#pragma once
// A generated dataset shared by the training tests: the small preset's train intersection
// (and optionally its test intersection), written once per test process into a temp folder.
#include <string>

#include "trafficloc/model/config.hpp"

namespace trafficloc::test {

// Root of the dataset (generated on first use).
const std::string& small_dataset();
// A tiny network configuration that trains in seconds on a CPU.
model::ModelConfig tiny_config();

}  // namespace trafficloc::test
