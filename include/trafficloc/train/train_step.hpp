#pragma once
// One training step's forward and backward on one image-tile pair: the network's outputs, the
// host losses of Sec. 4.6 (GAL, in-frustum BCE, ICL or NCL + DTA, fine CE + L2) and one
// backward() seeded with their gradients. The optimizer step is the caller's.
#include <cstdint>
#include <random>
#include <string>

#include "trafficloc/model/trafficloc_net.hpp"
#include "trafficloc/train/losses.hpp"
#include "trafficloc/train/training_sample.hpp"

namespace trafficloc::train {

struct LossSwitches {
  bool gal = true;          // Geometry-guided Attention Loss
  GalVariant gal_variant = GalVariant::bce;
  bool frustum = true;
  bool icl = true;          // false: NCL (inter-modal pairs only)
  bool dta = true;          // Dense Training Alignment
  bool fine = true;         // fine matching losses
  // Not in the paper: cross-entropy of every sampled group's coarse similarity row (divided by
  // the coarse temperature) at its true patch, a dense classification signal beside ICL + DTA
  // (on by default: it moved val RR from 5 % to 20 % when it was switched on).
  bool coarse_ce = true;
  int pairs = 64;           // kappa: sampled visible groups per step
  ContrastiveOptions contrastive;
};

struct StepLosses {
  double gal = 0, frustum = 0, coarse = 0, dta = 0, fine_ce = 0, fine_l2 = 0, coarse_ce = 0;
  int visible = 0, pairs = 0;
  double total() const { return gal + frustum + coarse + dta + fine_ce + fine_l2 + coarse_ce; }
};

// Runs forward + backward (gradients accumulate into the parameters). The sample must come
// from make_training_sample with the network's config.
StepLosses train_step(const model::TrafficLocNet& net, const TrainingSample& sample, const LossSwitches& switches,
                      std::mt19937_64& rng);

}  // namespace trafficloc::train
