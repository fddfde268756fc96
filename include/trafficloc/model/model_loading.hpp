#pragma once
// Loading a trained network from a model file (nn/model_file.hpp): the config stored in the
// file builds the network, then every tensor is checked and loaded. The shipped default model
// is models/trafficloc_edge.model.
#include <memory>
#include <string>

#include "trafficloc/model/trafficloc_net.hpp"

namespace trafficloc::model {

// Throws trafficloc::Error (one line) for a missing, truncated, corrupted or foreign file, or
// one whose tensors do not fit the config it carries.
std::unique_ptr<TrafficLocNet> load_model(Backend& backend, const std::string& path);
// $TRAFFICLOC_MODEL, else models/trafficloc_edge.model beside the executable's parent folder,
// else in the source tree. Throws when none exists.
std::string default_model_path();
// Writes the network's weights (fp16 for shipping, fp32 otherwise), atomically.
void save_model(const TrafficLocNet& net, const std::string& path, bool fp16);

}  // namespace trafficloc::model
