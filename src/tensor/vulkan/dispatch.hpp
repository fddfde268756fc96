#pragma once
// Helpers for recording the tensor kernels on a vk::Context. Buffers are bound whole (offset 0)
// and views pass their element offsets as push constants, so views need no alignment.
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
inline uint32_t off(const Tensor& t) { return u32(t.offset()); }
inline vk::Binding rd(const Tensor& t) { return vk::in(BufferSlice(t.buffer(), 0)); }
inline vk::Binding wr(const Tensor& t) { return vk::out(BufferSlice(t.buffer(), 0)); }
inline vk::Binding rw(const Tensor& t) { return vk::inout(BufferSlice(t.buffer(), 0)); }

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
