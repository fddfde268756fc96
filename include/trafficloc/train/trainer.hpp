#pragma once
// The training loop behind `trafficloc train`: image-tile pairs as in the paper (each epoch,
// B images per tile drawn from the tile's associated train images), Adam with the paper's
// step-decay schedule, a progress line, a CSV log, checkpoints that resume exactly (last.ckpt),
// and a weights file per epoch. Validation images (a fixed share of each train intersection's
// capture positions) are never trained on.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "trafficloc/model/config.hpp"
#include "trafficloc/model/trafficloc_net.hpp"
#include "trafficloc/train/train_step.hpp"

namespace trafficloc::train {

struct TrainOptions {
  std::string data;  // dataset root
  std::string out;   // run folder
  model::ModelConfig model;
  LossSwitches losses;
  SampleOptions sampling;
  int epochs = 25;
  int images_per_tile = 8;        // B
  int max_intersections = -1;     // use only the first n train intersections (-1: all)
  float lr = 5e-4f;
  // Learning-rate multiplier of the parameters that --init's model does not have (the fine
  // context head, refine blocks beyond its own): parts that join a settled model at zero grow
  // too slowly at the small rate the rest needs. A resume keeps it for the same parameters.
  double new_lr_scale = 1.0;
  int lr_halve_every = 5;         // epochs
  int warmup_steps = 0;           // linear warm-up of the learning rate
  // Linear decay of the learning rate to zero at this step of the run (counted in pairs, like
  // every step figure); the run ends there. 0: off.
  std::int64_t lr_anneal_steps = 0;
  // Pairs per optimizer update: their gradients are averaged, then clipped, then one Adam step.
  // Steps still count pairs; a checkpoint or a stop waits for the end of an update, and the
  // last update of an epoch takes the pairs left. 1: a step per pair.
  int accumulate = 1;
  double weight_decay = 0.05;     // decoupled (AdamW), as the authors train; 0: plain Adam
  // Clip the global gradient norm of all trainable parameters to this before each Adam step
  // (the authors' code: 0.5); 0: no clipping. The norm is logged either way.
  double clip_grad_norm = 0.5;
  int checkpoint_every = 200;     // steps
  double max_minutes = -1;        // stop (with a checkpoint) after this long; -1: no limit
  std::int64_t max_steps = 0;     // stop (with a checkpoint) after this many steps of this run; 0: no limit
  int validation_every_groups = 8;  // capture groups g with g % this == 0 are validation
  bool resume = false;
  std::string init;  // start from these weights (a model file of the same config), not from the seed
  std::uint64_t seed = 1;
  bool quiet = false;
  // Called after every epoch with the network: returns validation figures (JSON object text with
  // a numeric "score", higher is better) logged to val.jsonl; the best epoch is kept as
  // best.model. Empty: no validation.
  std::function<std::string(const model::TrafficLocNet&, int epoch)> validate;
};

struct Pair {
  int intersection = 0;  // index into the trainer's intersection list
  int tile = 0;          // index into the record's tiles
  int image = 0;         // index into the record's images
};

struct TrainReport {
  std::int64_t steps = 0;
  int epochs_done = 0;
  double seconds = 0;
  double samples_per_second = 0;
  bool finished = false;  // all epochs done (false: stopped by the time budget)
};

// Throws trafficloc::Error for a missing dataset, an out folder that holds another run (without
// resume) or a checkpoint that does not fit.
TrainReport train(const TrainOptions& options, Backend& backend);

// The training pairs of one epoch, shuffled (exposed for tests).
std::vector<Pair> epoch_pairs(const std::vector<std::vector<std::vector<int>>>& images_of_tile, int images_per_tile,
                              std::uint64_t seed, int epoch);

}  // namespace trafficloc::train
