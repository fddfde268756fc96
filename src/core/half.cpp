#include "trafficloc/core/half.hpp"

#include <bit>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

std::uint16_t float_to_half(float f) {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(f);
  const std::uint16_t sign = static_cast<std::uint16_t>((x >> 16) & 0x8000u);
  const std::uint32_t ax = x & 0x7fffffffu;
  if (ax >= 0x7f800000u) {  // inf or NaN; a NaN stays a (quiet) NaN with its top payload bits
    if (ax == 0x7f800000u) return sign | 0x7c00u;
    return static_cast<std::uint16_t>(sign | 0x7e00u | ((ax >> 13) & 0x3ffu));
  }
  if (ax >= 0x477ff000u) return sign | 0x7c00u;  // >= 65520 rounds to infinity
  if (ax >= 0x38800000u) {                       // normal half: rebias the exponent by 127 - 15
    std::uint32_t h = (ax - 0x38000000u) >> 13;
    const std::uint32_t rest = ax & 0x1fffu;
    if (rest > 0x1000u || (rest == 0x1000u && (h & 1u))) ++h;  // a carry into the exponent is right
    return static_cast<std::uint16_t>(sign | h);
  }
  // Denormal half (units of 2^-24): value = mantissa * 2^(e - 150) = h * 2^-24.
  const std::uint32_t e = ax >> 23;
  const int shift = 126 - static_cast<int>(e);
  if (shift > 24) return sign;  // below 2^-25 (float denormals included): rounds to zero
  const std::uint32_t mant = (ax & 0x7fffffu) | 0x800000u;
  std::uint32_t h = mant >> shift;
  const std::uint32_t rest = mant & ((1u << shift) - 1u), halfway = 1u << (shift - 1);
  if (rest > halfway || (rest == halfway && (h & 1u))) ++h;  // may become the smallest normal
  return static_cast<std::uint16_t>(sign | h);
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t e = (h >> 10) & 0x1fu, m = h & 0x3ffu;
  if (e == 31) return std::bit_cast<float>(sign | 0x7f800000u | (m << 13));
  if (e != 0) return std::bit_cast<float>(sign | ((e + 112u) << 23) | (m << 13));
  if (m == 0) return std::bit_cast<float>(sign);
  // Denormal: m * 2^-24, exact in float.
  const float v = static_cast<float>(m) * 0x1p-24f;
  return sign ? -v : v;
}

void floats_to_halves(std::span<const float> in, std::span<std::uint16_t> out) {
  TL_CHECK(in.size() == out.size(), "floats_to_halves: " << in.size() << " floats into " << out.size() << " halves");
  for (std::size_t i = 0; i < in.size(); ++i) out[i] = float_to_half(in[i]);
}

void halves_to_floats(std::span<const std::uint16_t> in, std::span<float> out) {
  TL_CHECK(in.size() == out.size(), "halves_to_floats: " << in.size() << " halves into " << out.size() << " floats");
  for (std::size_t i = 0; i < in.size(); ++i) out[i] = half_to_float(in[i]);
}

}  // namespace trafficloc
