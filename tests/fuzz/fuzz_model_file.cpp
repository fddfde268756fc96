// libFuzzer target: parse_model_file (fuzz_entries.hpp). Seeds: trafficloc_fuzz_seeds OUT model_file.
#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  trafficloc::fuzz::parse_model_file(data, size);
  return 0;
}
