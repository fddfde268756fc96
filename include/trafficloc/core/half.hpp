#pragma once
// IEEE 754 binary16 ("half") conversions: fp16 model files and fp16 tensors on Vulkan devices.
#include <cstddef>
#include <cstdint>
#include <span>

namespace trafficloc {

// Round to nearest, ties to even; overflow gives infinity, NaN stays NaN.
std::uint16_t float_to_half(float f);
// Exact (every half is a float).
float half_to_float(std::uint16_t h);

void floats_to_halves(std::span<const float> in, std::span<std::uint16_t> out);
void halves_to_floats(std::span<const std::uint16_t> in, std::span<float> out);

}  // namespace trafficloc
