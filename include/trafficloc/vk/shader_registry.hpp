#pragma once
// The SPIR-V kernels embedded at build time (cmake/Shaders.cmake), looked up by name.
// A kernel's name is its path under shaders/ without ".comp", e.g. "linalg/gemm_texel"; its
// fp16-storage build is that name with ".f16" (shaders/common/storage_precision.glsl).
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace trafficloc::vk {

struct ShaderBinary {
  std::string_view name;
  const unsigned char* code;  // SPIR-V words, 4-byte aligned
  std::size_t size_bytes;
};

std::span<const ShaderBinary> all_shaders();

// The registry name of kernel `name` built for fp32 or for fp16 storage.
inline std::string shader_build(std::string_view name, bool fp16_storage) {
  std::string s(name);
  if (fp16_storage) s += ".f16";
  return s;
}

// nullptr when no kernel has that name.
inline const ShaderBinary* find_shader(std::string_view name) {
  for (const ShaderBinary& s : all_shaders())
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace trafficloc::vk
