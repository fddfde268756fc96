#pragma once
// Training checkpoints: a model file of kind "checkpoint" (always fp32) holding the model's
// tensors, Adam's moments and step count, and the caller's training state (step, epoch, RNG
// states, training config) as JSON. Resuming from one continues bit for bit on the same backend.
#include <string>

#include "trafficloc/nn/adam.hpp"
#include "trafficloc/nn/model_file.hpp"
#include "trafficloc/nn/module.hpp"

namespace trafficloc::nn {

// Optimizer tensors are named "optimizer.m.<parameter name>", "optimizer.v.<parameter name>" and
// "optimizer.t" (the step count); the model may not use names under "optimizer.".
void save_checkpoint(const std::string& path, const Module& model, const Adam& optimizer,
                     const std::string& config_json, const std::string& state_json);
// Frozen parameters (a pretrained part the model rebuilds from its own files) are left out of
// the file; the state records their count and a hash of their values.
//
// Loads into an already built model and optimizer (the optimizer over model.parameters());
// returns the state JSON. Throws if the file is not a checkpoint or does not fit the model.
std::string load_checkpoint(const std::string& path, Module& model, Adam& optimizer);

// A checkpoint's weights completed with the frozen parameters it left out, taken from `model`
// (built the same way) after checking their hash; throws, naming `where`, when they differ.
std::vector<TensorRecord> with_omitted_frozen(std::vector<TensorRecord> weights, const std::string& state_json,
                                              const Module& model, const std::string& where);
// How many values a checkpoint's state says it left out (0 for other files).
std::int64_t omitted_frozen_values(const std::string& state_json);

}  // namespace trafficloc::nn
