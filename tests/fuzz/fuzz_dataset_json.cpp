// libFuzzer target: parse_dataset_json (fuzz_entries.hpp). Seeds: trafficloc_fuzz_seeds OUT dataset_json.
#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  trafficloc::fuzz::parse_dataset_json(data, size);
  return 0;
}
