#pragma once
// Helpers for recording the tensor kernels on a vk::Context. Buffers are bound whole (offset 0)
// and views pass their element offsets as push constants, so views need no alignment.
//
// Kernels are named by the tags of the generated shader_push_constants.hpp
// (shaders::nn_unary for shaders/nn/unary.comp), which carry the size of each shader's
// layout(push_constant) block as glslang reflects it; every dispatch checks its C++ push struct
// against that size at compile time.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "shader_push_constants.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/tensor.hpp"
#include "trafficloc/vk/context.hpp"
#include "trafficloc/vk/shader_registry.hpp"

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
// A storage binding of a view: from its aligned base through its last element (the kernels get
// contiguous views). Binding exactly this much lets the context refuse a view larger than the
// device's storage-buffer range instead of binding less than the kernel reads.
inline vk::Binding storage_binding(const Tensor& t, vk::Access access) {
  if (!t.buffer()) return {BufferSlice(t.buffer(), 0), 0, access};
  const std::size_t base = base_bytes(t);
  const std::size_t end = (std::size_t(t.offset()) + std::size_t(std::max<int64_t>(t.numel(), 1))) * t.element_bytes();
  return {BufferSlice(t.buffer(), base), std::min(end, t.buffer()->size_bytes()) - base, access};
}
inline vk::Binding rd(const Tensor& t) { return storage_binding(t, vk::Access::Read); }
inline vk::Binding wr(const Tensor& t) { return storage_binding(t, vk::Access::Write); }
inline vk::Binding rw(const Tensor& t) { return storage_binding(t, vk::Access::ReadWrite); }
// RGBA texel binding (RGBA32F, or RGBA16F for f16 tensors) and the view's offset in texels of
// four elements (the offset must be a multiple of 4).
inline vk::Binding texel_rd(const Tensor& t) {
  return {BufferSlice(t.buffer(), base_bytes(t, true)), 0, vk::Access::Read,
          t.dtype() == DType::F16 ? vk::BindAs::UniformTexelRGBA16F : vk::BindAs::UniformTexelRGBA32F};
}
inline uint32_t texel_off4(const Tensor& t) {
  const std::size_t e = t.element_bytes();
  return u32(int64_t((std::size_t(t.offset()) * e - base_bytes(t, true)) / (4 * e)));
}

// The registry name of Shader for tensors like `any`: its fp16-storage build for f16 tensors
// (shaders/common/storage_precision.glsl). Every real tensor a kernel binds has `any`'s dtype.
template <class Shader>
std::string kernel_name(const Tensor& any) {
  return vk::shader_build(Shader::name, any.dtype() == DType::F16);
}

// The push struct recorded for Shader must have exactly the size of the shader's block: a
// larger one would write past it, a smaller one leave members of the block undefined.
template <class Shader, class Push>
constexpr void check_push() {
  static_assert(std::is_trivially_copyable_v<Push>, "push constants must be trivially copyable");
  static_assert(sizeof(Push) <= 128, "push constants exceed the 128 bytes every Vulkan device has");
  static_assert(sizeof(Push) == Shader::push_bytes,
                "push-constant struct does not match the size of its shader's push-constant block");
}

// Records Shader with specialization constants `spec` over gx x gy x gz workgroups; a shader
// that takes its workgroup size as a constant (TL_LOCAL_SIZE_X_ID) is given `local_size_x`.
template <class Shader, class Push>
void dispatch(const Tensor& any, std::vector<uint32_t> spec, std::initializer_list<vk::Binding> bindings,
              const Push& push, uint32_t gx, uint32_t gy, uint32_t gz, uint32_t local_size_x = 0) {
  check_push<Shader, Push>();
  context_of(any).dispatch(vk::Kernel{kernel_name<Shader>(any), std::move(spec), local_size_x}, bindings, push, gx, gy,
                           gz);
}

// Records a 1-D dispatch of n invocations, spread over a 2-D grid when the group count exceeds
// the 65535 that every device supports in x. The workgroup size is `local` or the device's
// largest below it (the shader takes it as a specialization constant, TL_LOCAL_SIZE_X_ID).
// `spec` are the shader's own specialization constants (one pipeline per distinct set).
template <class Shader, class Push>
void run_1d(const Tensor& any, std::initializer_list<vk::Binding> bindings, const Push& push, int64_t n,
            uint32_t local, std::vector<uint32_t> spec = {}) {
  check_push<Shader, Push>();
  if (n <= 0) return;
  vk::Context& ctx = context_of(any);
  const uint32_t size = ctx.local_size(local);
  const int64_t groups = (n + size - 1) / size;
  const uint32_t gx = static_cast<uint32_t>(std::min<int64_t>(groups, ctx.device().max_workgroup_count[0]));
  const uint32_t gy = u32((groups + gx - 1) / gx);
  ctx.dispatch(vk::Kernel{kernel_name<Shader>(any), std::move(spec), size}, bindings, push, gx, gy, 1);
}

}  // namespace trafficloc::tensor::vulkan
