// libFuzzer target: parse_tfjs (fuzz_entries.hpp). Seeds: trafficloc_fuzz_seeds OUT tfjs.
#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  trafficloc::fuzz::parse_tfjs(data, size);
  return 0;
}
