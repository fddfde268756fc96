#pragma once
// Shared by the localization tests: a generated intersection (the small
// preset's train intersection) and a tiny network trained briefly on one of its
// images, both made once per build of the test binary (kept beside it, guarded
// by a lock so parallel test processes wait for one another instead of training
// twice).
#include <string>

#include "train/train_fixture.hpp"  // tiny_config()

namespace trafficloc::test {

struct LocalizeFixture {
  std::string dataset;          // dataset root
  std::string intersection;     // the intersection's name
  int image = 0;                // the training image the tiny model was trained on
  std::string trained_model;    // the tiny network after training
  std::string untrained_model;  // the same network at its initialisation
  double train_seconds = 0;     // time the training took (when this process trained it)
};

const LocalizeFixture& localize_fixture();

}  // namespace trafficloc::test
