#include "trafficloc/cpu/cpu_backend.hpp"

#include <Eigen/Core>
#include <cstdlib>
#include <cstring>
#include <new>

#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/parallel_for.hpp"

namespace trafficloc::cpu {

namespace {

// 64-byte aligned host memory (Eigen and AVX-512 like aligned rows).
class HostBuffer final : public Buffer {
 public:
  HostBuffer(std::size_t bytes, Backend& owner) : bytes_(bytes), owner_(owner) {
    const std::size_t rounded = (std::max<std::size_t>(bytes, 1) + 63) / 64 * 64;
    data_ = std::aligned_alloc(64, rounded);
    if (!data_) throw std::bad_alloc();
  }
  ~HostBuffer() override { std::free(data_); }
  std::size_t size_bytes() const override { return bytes_; }
  Backend& backend() const override { return owner_; }
  void* host_data() const override { return data_; }

 private:
  std::size_t bytes_;
  Backend& owner_;
  void* data_;
};

}  // namespace

CpuBackend::CpuBackend(int threads) : threads_(threads > 0 ? threads : default_cpu_threads()) {}

std::string CpuBackend::name() const { return "cpu (eigen, " + std::to_string(threads_) + " threads)"; }

BufferPtr CpuBackend::allocate(std::size_t bytes) { return std::make_shared<HostBuffer>(bytes, *this); }

float* CpuBackend::data(const BufferSlice& s) {
  TL_CHECK(s.buffer, "cpu backend: empty buffer slice");
  TL_CHECK(s.buffer->backend().kind() == BackendKind::CPU, "cpu backend: the buffer belongs to another backend");
  TL_CHECK(s.offset <= s.buffer->size_bytes(), "cpu backend: slice offset past the end of the buffer");
  return reinterpret_cast<float*>(static_cast<unsigned char*>(s.buffer->host_data()) + s.offset);
}

void CpuBackend::upload(const BufferSlice& dst, const void* src, std::size_t bytes) {
  TL_CHECK(dst.offset + bytes <= dst.buffer->size_bytes(), "cpu upload: " << bytes << " bytes overflow the buffer");
  std::memcpy(data(dst), src, bytes);
}

void CpuBackend::download(const BufferSlice& src, void* dst, std::size_t bytes) {
  TL_CHECK(src.offset + bytes <= src.buffer->size_bytes(), "cpu download: " << bytes << " bytes overflow the buffer");
  std::memcpy(dst, data(src), bytes);
}

}  // namespace trafficloc::cpu
