// All fuzz targets by name, for the seed generator and the replay test.
#include <stdexcept>

#include "fuzz_entries.hpp"
#include "seeds.hpp"

namespace trafficloc::fuzz {

namespace {
bool is_file_target(const std::string& t) {
  for (const std::string& n : file_target_names())
    if (n == t) return true;
  return false;
}
}  // namespace

const std::vector<std::string>& target_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = file_target_names();
    for (const std::string& m : model_target_names()) n.push_back(m);
    return n;
  }();
  return names;
}

bool run_target(const std::string& target, const std::uint8_t* data, std::size_t size) {
  if (target == "pcd") return parse_pcd(data, size);
  if (target == "ply") return parse_ply(data, size);
  if (target == "image") return parse_image(data, size);
  if (target == "dataset_json") return parse_dataset_json(data, size);
  if (target == "model_file") return parse_model_file(data, size);
  if (target == "tfjs") return parse_tfjs(data, size);
  throw std::invalid_argument("unknown fuzz target '" + target + "'");
}

std::vector<Seed> make_seeds(const std::string& target, const std::string& work) {
  return is_file_target(target) ? make_file_seeds(target, work) : make_model_seeds(target, work);
}

}  // namespace trafficloc::fuzz
