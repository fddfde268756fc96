// libFuzzer target: parse_ply (fuzz_entries.hpp). Seeds: trafficloc_fuzz_seeds OUT ply.
#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  trafficloc::fuzz::parse_ply(data, size);
  return 0;
}
