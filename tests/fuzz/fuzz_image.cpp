// libFuzzer target: parse_image (fuzz_entries.hpp). Seeds: trafficloc_fuzz_seeds OUT image.
#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  trafficloc::fuzz::parse_image(data, size);
  return 0;
}
