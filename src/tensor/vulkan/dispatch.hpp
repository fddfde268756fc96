#pragma once
// Helpers for recording the tensor kernels on a vk::Context. Buffers are bound whole (offset 0)
// and views pass their element offsets as push constants, so views need no alignment.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/tensor.hpp"
#include "trafficloc/vk/context.hpp"

namespace trafficloc::tensor::vulkan {

vk::Context& context_of(const Tensor& t);

inline uint32_t u32(int64_t v) {
  TL_CHECK(v >= 0 && v <= int64_t(0xffffffffu), "vulkan kernels: size " << v << " exceeds 32 bits");
  return static_cast<uint32_t>(v);
}
// A view is bound from the last aligned offset at or before its first element (so that the
// binding's range, which devices cap, starts near the data), and the shader is told the
// remaining element offset.
std::size_t binding_alignment(const Tensor& t, bool texel);
inline std::size_t base_bytes(const Tensor& t, bool texel = false) {
  const std::size_t a = binding_alignment(t, texel);
  return std::size_t(t.offset()) * t.element_bytes() / a * a;
}
inline uint32_t off(const Tensor& t) {
  return u32(int64_t((std::size_t(t.offset()) * t.element_bytes() - base_bytes(t)) / t.element_bytes()));
}
inline vk::Binding rd(const Tensor& t) { return vk::in(BufferSlice(t.buffer(), base_bytes(t))); }
inline vk::Binding wr(const Tensor& t) { return vk::out(BufferSlice(t.buffer(), base_bytes(t))); }
inline vk::Binding rw(const Tensor& t) { return vk::inout(BufferSlice(t.buffer(), base_bytes(t))); }
// RGBA32F texel binding and the view's offset in 16-byte texels (offset must be a multiple of 4).
inline vk::Binding texel_rd(const Tensor& t) {
  return vk::texel_in(BufferSlice(t.buffer(), base_bytes(t, true)));
}
inline uint32_t texel_off4(const Tensor& t) {
  return u32(int64_t((std::size_t(t.offset()) * 4 - base_bytes(t, true)) / 16));
}

// Records a 1-D dispatch of n invocations (local size `local`), spread over a 2-D grid when
// the group count exceeds the 65535 that every device supports in x.
template <class Push>
void run_1d(const Tensor& any, const char* kernel, std::initializer_list<vk::Binding> bindings,
            const Push& push, int64_t n, uint32_t local) {
  if (n <= 0) return;
  const int64_t groups = (n + local - 1) / local;
  const uint32_t gx = static_cast<uint32_t>(std::min<int64_t>(groups, 65535));
  const uint32_t gy = u32((groups + gx - 1) / gx);
  context_of(any).dispatch(vk::Kernel{kernel}, bindings, push, gx, gy, 1);
}

}  // namespace trafficloc::tensor::vulkan
