#pragma once
// Seed files for the fuzz targets, written by the project's own writers (point clouds, PNG,
// dataset JSON, model files and checkpoints) or, for the TF.js importer and JPEG, by small
// hand-built files: each target gets valid files and a few slightly broken ones.
#include <cstdint>
#include <string>
#include <vector>

namespace trafficloc::fuzz {

struct Seed {
  std::string name;                // file name in the corpus folder
  std::vector<std::uint8_t> bytes;
  bool valid = true;               // what the target's entry must answer for the seed as it is
};

// The seeds of one target of target_names(); `work` is a folder for temporary files.
std::vector<Seed> make_seeds(const std::string& target, const std::string& work);  // targets.cpp
std::vector<Seed> make_file_seeds(const std::string& target, const std::string& work);   // seeds_files.cpp
std::vector<Seed> make_model_seeds(const std::string& target, const std::string& work);  // seeds_models.cpp

}  // namespace trafficloc::fuzz
