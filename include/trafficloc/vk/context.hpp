#pragma once
// The Vulkan compute runtime: one device, one compute queue, sub-allocated memory, pipelines
// created on first use and cached, many dispatches recorded into one command buffer with
// automatic barriers, one submit per flush(), fences for completion, optional timestamps.
//
//   vk::Context& ctx = backend.context();
//   ctx.dispatch({"nn/relu"}, {vk::in(x), vk::out(y)}, push, groups_x);
//   ctx.flush();   // submit; the host may work meanwhile
//   ctx.finish();  // wait
//
// Binding i of the dispatch is descriptor binding i of set 0 in the shader. Push constants are
// at most 128 bytes. Vulkan types stay out of this header.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "trafficloc/core/backend.hpp"
#include "trafficloc/vk/device_info.hpp"
#include "trafficloc/vk/device_profile.hpp"
#include "trafficloc/vk/error.hpp"
#include "trafficloc/vk/profiler.hpp"

namespace trafficloc::vk {

struct ContextOptions {
  std::string device;         // index or name substring; empty: TRAFFICLOC_DEVICE, then default order
  bool validation = false;    // also on when TRAFFICLOC_VALIDATION=1
  bool profiling = false;     // timestamps around each dispatch (also TRAFFICLOC_PROFILE=1)
  bool force_staging = false; // device-local memory + staging copies even on unified memory
                              // (tests the discrete-GPU path; also TRAFFICLOC_VK_FORCE_STAGING=1)
  std::string pipeline_cache_dir;  // empty: $XDG_CACHE_HOME/trafficloc or ~/.cache/trafficloc;
                                   // "none" disables the on-disk pipeline cache
  std::size_t block_bytes = std::size_t(64) << 20;  // memory block size for sub-allocation
  // Caps the limits the runtime plans with (device_profile.hpp): a built-in profile's name;
  // empty: TRAFFICLOC_DEVICE_PROFILE, "none": the device's own limits. `profile`, when set,
  // takes precedence (a custom profile, for tests).
  std::string device_profile;
  std::optional<DeviceProfile> profile;
  // Runs each pipeline's first dispatch alone (submitted and waited for) and records its host
  // time: on devices that compile kernels at their first dispatch (lavapipe) that is the compile
  // cost, itemised (bench startup). Also TRAFFICLOC_TIME_FIRST_DISPATCH=1. Slows the first run.
  bool time_first_dispatches = false;
};

// One pipeline's first dispatch under ContextOptions::time_first_dispatches.
struct FirstDispatch {
  std::string kernel;  // the pipeline's label, "nn/unary[3]/256"
  double ms = 0;       // recording, submission and execution of that one dispatch
};

enum class Access { Read, Write, ReadWrite };
enum class BindAs {
  StorageBuffer,        // layout(std430) buffer
  UniformTexelRGBA32F,  // uniform samplerBuffer read with texelFetch, 16-byte texels
  UniformTexelRGBA16F,  // the same over fp16 storage, 8-byte texels (texelFetch returns fp32)
  UniformTexelR32F,     // uniform samplerBuffer, 4-byte texels
};

struct Binding {
  BufferSlice slice;
  std::size_t range = 0;  // bytes; 0 means to the end of the buffer
  Access access = Access::Read;
  BindAs as = BindAs::StorageBuffer;
};
inline Binding in(const BufferSlice& s, std::size_t range = 0) { return {s, range, Access::Read, BindAs::StorageBuffer}; }
inline Binding out(const BufferSlice& s, std::size_t range = 0) { return {s, range, Access::Write, BindAs::StorageBuffer}; }
inline Binding inout(const BufferSlice& s, std::size_t range = 0) { return {s, range, Access::ReadWrite, BindAs::StorageBuffer}; }
inline Binding texel_in(const BufferSlice& s, std::size_t range = 0) { return {s, range, Access::Read, BindAs::UniformTexelRGBA32F}; }

// A kernel by registry name (shaders/<name>.comp) and its specialization constants, given as
// 32-bit words for constant_id 0, 1, ... (use float_bits() for float constants).
// Shaders whose workgroup size the runtime chooses declare
//   layout(local_size_x_id = TL_LOCAL_SIZE_X_ID) in;   (shaders/common/nn_common.glsl)
// and are given `local_size_x` (Context::local_size() fits a preferred size to the device).
struct Kernel {
  std::string name;
  std::vector<uint32_t> spec = {};
  uint32_t local_size_x = 0;  // 0: the shader's own size
};
inline constexpr uint32_t kLocalSizeXConstantId = 100;  // = TL_LOCAL_SIZE_X_ID in the shaders
uint32_t float_bits(float f);

// Identifies one flush(); wait() on it returns when that submission has completed.
using Ticket = uint64_t;

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // The device's limits, capped by the device profile when one is in effect.
  const DeviceInfo& device() const;
  // The largest 1-D workgroup size not above `preferred` that the device allows.
  uint32_t local_size(uint32_t preferred) const;
  const ContextOptions& options() const;
  Profiler& profiler();
  bool profiling() const;
  bool unified_memory() const;  // buffers are host-visible, no staging

  // Buffers are sub-allocated from large memory blocks. `owner` is what Buffer::backend()
  // returns (the VulkanBackend).
  BufferPtr allocate(std::size_t bytes, Backend& owner);
  // Host <-> buffer copies. Both are ordered after previously recorded work; download waits.
  void upload(const BufferSlice& dst, const void* src, std::size_t bytes);
  void download(const BufferSlice& src, void* dst, std::size_t bytes);

  // Records a dispatch of gx*gy*gz workgroups. Barriers against earlier recorded work are
  // inserted automatically from the bindings' access modes.
  void dispatch(const Kernel& kernel, std::span<const Binding> bindings, const void* push,
                std::size_t push_bytes, uint32_t gx, uint32_t gy = 1, uint32_t gz = 1);
  template <class Push>
  void dispatch(const Kernel& kernel, std::initializer_list<Binding> bindings, const Push& push,
                uint32_t gx, uint32_t gy = 1, uint32_t gz = 1) {
    dispatch(kernel, std::span<const Binding>(bindings.begin(), bindings.size()), &push,
             sizeof(Push), gx, gy, gz);
  }
  // Records a fill of `bytes` (multiple of 4) with a 32-bit pattern, or a buffer copy.
  void fill(const BufferSlice& dst, std::size_t bytes, uint32_t value);
  void copy(const BufferSlice& src, const BufferSlice& dst, std::size_t bytes);
  // Records one copy of `rows` rows of `row_bytes`, rows `src_pitch` / `dst_pitch` bytes apart.
  void copy_rows(const BufferSlice& src, std::size_t src_pitch, const BufferSlice& dst, std::size_t dst_pitch,
                 std::size_t rows, std::size_t row_bytes);

  // Creates (and on lavapipe JIT-compiles, by running it once on empty input is not possible,
  // so this only builds) the pipeline ahead of the first dispatch.
  void prepare(const Kernel& kernel, std::span<const BindAs> layout);

  // Submits the recorded commands; returns at once. No-op ticket when nothing is recorded.
  Ticket flush();
  void wait(Ticket ticket);
  bool done(Ticket ticket);
  // flush() + wait for everything submitted.
  void finish();

  // Counters for tests and benchmarks.
  uint64_t dispatch_count() const;  // dispatches recorded since creation
  uint64_t submit_count() const;    // vkQueueSubmit calls since creation
  uint64_t barrier_count() const;   // pipeline barriers recorded since creation
  // Kernels run on the host because the device cannot bind their buffers (see
  // src/tensor/vulkan/host_fallback.hpp): how many.
  void count_host_fallback();
  uint64_t host_fallback_count() const;
  const std::vector<FirstDispatch>& first_dispatches() const;
  std::size_t memory_reserved_bytes() const;  // device memory held in blocks
  std::size_t memory_in_use_bytes() const;    // bytes in live buffers

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Sends one deliberately invalid call through the validation layer (tests that the messenger
// catches it); returns false when validation is not enabled on this context.
bool provoke_validation_error_for_test(Context& ctx);

}  // namespace trafficloc::vk
