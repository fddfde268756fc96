#pragma once
// The fallback for kernels whose shader binds more storage buffers than the device allows in
// one stage (Vulkan guarantees only 4; the `vulkan-minimum` profile has exactly that): the CPU
// backend's kernel runs on host copies of the tensors, and the tensors it changed are uploaded
// back. Slow (a synchronisation and two copies) but exact, so every op works on every legal
// device; the devices of the built-in embedded profiles bind enough and never take it.
#include <cstring>
#include <deque>
#include <type_traits>
#include <utility>
#include <vector>

#include "../kernels.hpp"
#include "dispatch.hpp"
#include "trafficloc/core/half.hpp"

namespace trafficloc::tensor::vulkan {

// Whether a shader with `storage_buffers` storage-buffer bindings can run on the device of `any`.
inline bool binds(const Tensor& any, uint32_t storage_buffers) {
  return storage_buffers <= context_of(any).device().max_storage_buffers_per_stage;
}

Backend& host_backend();
void count_host_fallback(const Tensor& any);

namespace host_fallback_detail {

inline const unsigned char* host_bytes(const Tensor& t) {
  return static_cast<const unsigned char*>(t.buffer()->host_data()) + std::size_t(t.offset()) * t.element_bytes();
}

struct HostCopy {
  const Tensor* device;
  Tensor host;
  std::vector<unsigned char> before;
};

template <class T>
T&& host_arg(T&& value, std::deque<HostCopy>&) {
  return std::forward<T>(value);
}
// f16 tensors get f32 host copies (the CPU kernels compute in f32), rounded back on upload.
inline const Tensor& host_arg(const Tensor& t, std::deque<HostCopy>& copies) {
  if (!t.defined()) return t;
  const DType host_dtype = t.dtype() == DType::F16 ? DType::F32 : t.dtype();
  HostCopy& c = copies.emplace_back(HostCopy{&t, t.to(host_backend(), host_dtype), {}});
  const unsigned char* bytes = host_bytes(c.host);
  c.before.assign(bytes, bytes + c.host.bytes());
  return c.host;
}

}  // namespace host_fallback_detail

// Runs cpu_kernels().*kernel(args...) with every Tensor argument replaced by a host copy, then
// uploads the copies whose bytes changed (so an input aliasing an output is not written back).
template <class R, class... Params, class... Args>
R on_host(R (detail::Kernels::*kernel)(Params...), const Tensor& any, Args&&... args) {
  using namespace host_fallback_detail;
  count_host_fallback(any);
  std::deque<HostCopy> copies;  // a deque: references to its elements stay valid as it grows
  auto upload_changed = [&] {
    for (HostCopy& c : copies) {
      const unsigned char* now = host_bytes(c.host);
      if (std::memcmp(now, c.before.data(), c.before.size()) == 0) continue;
      if (c.device->dtype() == DType::F16) {
        std::vector<std::uint16_t> halves(static_cast<std::size_t>(c.host.numel()));
        floats_to_halves({reinterpret_cast<const float*>(now), halves.size()}, halves);
        c.device->backend().upload(c.device->slice(), halves.data(), c.device->bytes());
      } else {
        c.device->backend().upload(c.device->slice(), now, c.host.bytes());
      }
    }
  };
  if constexpr (std::is_void_v<R>) {
    (detail::cpu_kernels().*kernel)(host_arg(std::forward<Args>(args), copies)...);
    upload_changed();
  } else {
    R result = (detail::cpu_kernels().*kernel)(host_arg(std::forward<Args>(args), copies)...);
    upload_changed();
    return result;
  }
}

}  // namespace trafficloc::tensor::vulkan
