// libFuzzer target: parse_pcd (fuzz_entries.hpp). Seeds: trafficloc_fuzz_seeds OUT pcd.
#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  trafficloc::fuzz::parse_pcd(data, size);
  return 0;
}
