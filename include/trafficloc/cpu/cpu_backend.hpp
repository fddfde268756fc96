#pragma once
// The CPU backend: trafficloc::Backend with Eigen (threads from cpu/parallel_for.hpp). It is the
// reference every shader is tested against and the fast path where no GPU is present.
#include "trafficloc/core/backend.hpp"

namespace trafficloc::cpu {

class CpuBackend final : public Backend {
 public:
  // threads = 0: TRAFFICLOC_THREADS, or all cores this process may run on.
  explicit CpuBackend(int threads = 0);

  BackendKind kind() const override { return BackendKind::CPU; }
  std::string name() const override;
  int threads() const { return threads_; }

  BufferPtr allocate(std::size_t bytes) override;
  void upload(const BufferSlice& dst, const void* src, std::size_t bytes) override;
  void download(const BufferSlice& src, void* dst, std::size_t bytes) override;
  void gemm(const GemmDesc& desc, const BufferSlice& a, const BufferSlice& b,
            const BufferSlice& c, const BufferSlice& bias = {}) override;
  void flush() override {}
  void finish() override {}

  // Typed host pointer into a CPU buffer slice (checked: the slice must belong to a CPU backend).
  static float* data(const BufferSlice& s);

 private:
  int threads_;
};

}  // namespace trafficloc::cpu
