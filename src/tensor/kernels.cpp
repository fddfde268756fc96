// Backend selection for kernels, the dtype-aware GEMM and small helpers shared by the ops.
#include "kernels.hpp"

#include "cpu/gemm_f64.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/flop_count.hpp"

namespace trafficloc::tensor::detail {

Kernels& kernels_for(const Tensor& t) {
  return t.backend().kind() == BackendKind::CPU ? cpu_kernels() : vulkan_kernels();
}

void gemm(const GemmDesc& desc, const Tensor& a, const Tensor& b, const Tensor& c,
          const Tensor& bias) {
  desc.validate();
  check_same_backend(a, b, "gemm");
  check_same_backend(a, c, "gemm");
  TL_CHECK(a.dtype() == b.dtype() && a.dtype() == c.dtype(), "gemm: mixed dtypes");
  TL_CHECK(a.numel() >= desc.a_extent() && b.numel() >= desc.b_extent() &&
               c.numel() >= desc.c_extent(),
           "gemm: operand views are smaller than the description needs");
  if (desc.bias != BiasMode::None) {
    TL_CHECK(bias.defined() && bias.numel() >= desc.bias_extent(), "gemm: bias too small");
    check_same_backend(a, bias, "gemm");
  }
  FlopCount::add(desc.flops());
  if (a.dtype() == DType::F64) {
    cpu::gemm_f64(desc, a, b, c, desc.bias != BiasMode::None ? bias : Tensor());
    return;
  }
  TL_CHECK(a.dtype() == DType::F32 || a.dtype() == DType::F16, "gemm: wants real tensors");
  GemmDesc d = desc;
  d.fp16_storage = a.dtype() == DType::F16;
  a.backend().gemm(d, a.slice(), b.slice(), c.slice(), desc.bias != BiasMode::None ? bias.slice() : BufferSlice());
}

// The defaults of the optional kernels: no fused version, the op runs its general form.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#define TL_KERNEL(name, params)
#define TL_KERNEL_OPTIONAL(name, params, cpu, vulkan) \
  bool Kernels::name params { return false; }
#include "kernel_list.inc"
#undef TL_KERNEL
#undef TL_KERNEL_OPTIONAL
#pragma GCC diagnostic pop

Tensor empty_like(const Tensor& t) { return Tensor::empty(t.backend(), t.shape(), t.dtype()); }
Tensor empty_like(const Tensor& t, Shape shape, DType dtype) {
  return Tensor::empty(t.backend(), std::move(shape), dtype);
}
Tensor zeros_like(const Tensor& t) { return Tensor::zeros(t.backend(), t.shape(), t.dtype()); }

int normalize_axis(int axis, int rank) {
  const int a = axis < 0 ? axis + rank : axis;
  TL_CHECK(0 <= a && a < rank, "tensor: axis " << axis << " out of range for rank " << rank);
  return a;
}

void check_same_backend(const Tensor& a, const Tensor& b, const char* op) {
  TL_CHECK(a.defined() && b.defined(), op << ": undefined tensor");
  TL_CHECK(&a.backend() == &b.backend(), op << ": tensors live on different backends");
}

void check_real(const Tensor& t, const char* op) {
  TL_CHECK(t.defined(), op << ": undefined tensor");
  TL_CHECK(t.dtype() != DType::I32, op << ": wants a real (f32/f64/f16) tensor");
}

}  // namespace trafficloc::tensor::detail
