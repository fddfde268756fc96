#pragma once
// A compute backend: owns memory and runs kernels on it. Two implementations share this
// interface: the CPU backend (Eigen; the reference for every shader) and the Vulkan backend.
// Work may be queued asynchronously; download() and finish() wait for it.
#include <cstddef>
#include <memory>
#include <string>

#include "trafficloc/core/gemm.hpp"

namespace trafficloc {

class Backend;

enum class BackendKind { CPU, Vulkan };

// Untyped storage on one backend. Created by Backend::allocate; freed when the last
// shared_ptr goes (the Vulkan backend keeps buffers alive while queued work uses them).
class Buffer : public std::enable_shared_from_this<Buffer> {
 public:
  virtual ~Buffer() = default;
  virtual std::size_t size_bytes() const = 0;
  virtual Backend& backend() const = 0;
  // Host pointer when the memory is host-visible (CPU backend, unified-memory GPUs), else null.
  // Only valid to touch after the backend has finished the work that uses the buffer.
  virtual void* host_data() const = 0;
};

using BufferPtr = std::shared_ptr<Buffer>;

// A region of a buffer, in bytes.
struct BufferSlice {
  Buffer* buffer = nullptr;
  std::size_t offset = 0;
  BufferSlice() = default;
  BufferSlice(Buffer& b, std::size_t off = 0) : buffer(&b), offset(off) {}
  BufferSlice(const BufferPtr& b, std::size_t off = 0) : buffer(b.get()), offset(off) {}
  explicit operator bool() const { return buffer != nullptr; }
};

// Checks that the operands of a GEMM are given and large enough for `desc` (throws
// trafficloc::Error naming the operand); every backend calls it before running the product.
void check_gemm_operands(const GemmDesc& desc, const BufferSlice& a, const BufferSlice& b,
                         const BufferSlice& c, const BufferSlice& bias);

class Backend {
 public:
  virtual ~Backend() = default;
  virtual BackendKind kind() const = 0;
  virtual std::string name() const = 0;  // "cpu (eigen, 2 threads)", "vulkan: llvmpipe ..."
  // Whether tensors may be stored as fp16 (DType::F16): Vulkan devices with 16-bit storage
  // buffers, where the kernels read fp16 and compute in fp32.
  virtual bool supports_f16_storage() const { return false; }
  // Whether fp16 storage is the better default (Precision::automatic): where it halves the
  // memory traffic that bounds the network, on GPUs. Implies supports_f16_storage().
  virtual bool prefers_f16_storage() const { return false; }

  virtual BufferPtr allocate(std::size_t bytes) = 0;
  // Copies host data into a buffer. Ordered after previously queued work.
  virtual void upload(const BufferSlice& dst, const void* src, std::size_t bytes) = 0;
  // Waits for queued work, then copies buffer contents to the host.
  virtual void download(const BufferSlice& src, void* dst, std::size_t bytes) = 0;

  // C = act(alpha op(A) op(B) + beta C + bias); see GemmDesc. bias may be empty.
  virtual void gemm(const GemmDesc& desc, const BufferSlice& a, const BufferSlice& b,
                    const BufferSlice& c, const BufferSlice& bias = {}) = 0;

  // Starts queued work without waiting (lets the host overlap its own work).
  virtual void flush() = 0;
  // Waits until all queued work is done.
  virtual void finish() = 0;
};

}  // namespace trafficloc
