#pragma once
// Loading a trained network from a model file (nn/model_file.hpp): the config stored in the
// file builds the network, then every tensor is checked and loaded. The shipped default model
// is models/trafficloc_edge.model.
#include <memory>
#include <string>

#include "trafficloc/model/trafficloc_net.hpp"

namespace trafficloc::model {

// How a network stores its weights and activations for inference.
enum class Precision {
  automatic,  // fp16 where the backend prefers it (Backend::prefers_f16_storage: GPUs), else fp32
  fp32,
  fp16,  // refused on a backend without fp16 storage
};
// "auto", "fp32", "fp16"; throws trafficloc::Error for anything else.
Precision precision_from_string(const std::string& name);
const char* to_string(Precision p);
// The storage dtype `precision` means on `backend` (F32 or F16).
tensor::DType inference_storage(const Backend& backend, Precision precision);

// Throws trafficloc::Error (one line) for a missing, truncated, corrupted or foreign file, or
// one whose tensors do not fit the config it carries. The network is in eval mode, stored as
// `precision` asks (fp32 for training: fp16 networks have no gradients).
std::unique_ptr<TrafficLocNet> load_model(Backend& backend, const std::string& path,
                                          Precision precision = Precision::fp32);
// $TRAFFICLOC_MODEL, else models/trafficloc_edge.model beside the executable's parent folder,
// else in the source tree. Throws when none exists.
std::string default_model_path();
// Writes the network's weights (fp16 for shipping, fp32 otherwise), atomically.
void save_model(const TrafficLocNet& net, const std::string& path, bool fp16);

}  // namespace trafficloc::model
