#pragma once
// The Vulkan backend: trafficloc::Backend on a vk::Context. GEMM picks its variant from the
// device limits: texel-buffer loads where maxTexelBufferElements allows, else storage buffers.
#include <memory>

#include "trafficloc/core/backend.hpp"
#include "trafficloc/vk/context.hpp"

namespace trafficloc::vk {

enum class GemmVariant { Auto, Texel, Storage };

class VulkanBackend final : public Backend {
 public:
  explicit VulkanBackend(const ContextOptions& options = {});
  ~VulkanBackend() override;

  BackendKind kind() const override { return BackendKind::Vulkan; }
  std::string name() const override;
  Context& context() { return *context_; }
  // 16-bit storage buffers enabled on the device (its own feature, under the device profile).
  bool supports_f16_storage() const override { return context_->device().storage_buffer_16bit; }
  // On a GPU, or on a CPU device standing in for one under a device profile. Not on a CPU
  // device itself (lavapipe): it converts fp16 in its generated code and ran the network
  // 1.10-1.17x slower with fp16 than with fp32, for the same resident memory.
  bool prefers_f16_storage() const override;

  BufferPtr allocate(std::size_t bytes) override;
  void upload(const BufferSlice& dst, const void* src, std::size_t bytes) override;
  void download(const BufferSlice& src, void* dst, std::size_t bytes) override;
  void gemm(const GemmDesc& desc, const BufferSlice& a, const BufferSlice& b,
            const BufferSlice& c, const BufferSlice& bias = {}) override;
  void flush() override;
  void finish() override;

  // Forces a GEMM variant (tests and benchmarks); Auto chooses from the device limits.
  void set_gemm_variant(GemmVariant v) { gemm_variant_ = v; }
  GemmVariant gemm_variant() const;

 private:
  std::unique_ptr<Context> context_;
  GemmVariant gemm_variant_ = GemmVariant::Auto;
  BufferPtr scratch_;  // packing space for GEMM operands that need it
};

}  // namespace trafficloc::vk
