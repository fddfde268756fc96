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
// Loads into an already built model and optimizer (the optimizer over model.parameters());
// returns the state JSON. Throws if the file is not a checkpoint or does not fit the model.
std::string load_checkpoint(const std::string& path, Module& model, Adam& optimizer);

}  // namespace trafficloc::nn
