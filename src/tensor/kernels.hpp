#pragma once
// The kernels behind the ops, one interface implemented twice: CPU (templated C++, fp32 and
// fp64, the reference) and Vulkan (GLSL compute shaders, fp32). The interface and both
// implementations' override lists are generated from kernel_list.inc, where each kernel's
// signature and comment stand once. GEMMs do not go through this interface: see gemm() below.
#include <cstdint>
#include <vector>

#include "trafficloc/core/gemm.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor::detail {

// Codes shared with the shaders: UnaryOp with shaders/common/nn_activation.glsl, BinaryOp with
// shaders/nn/binary.comp, ReduceOp with shaders/nn/reduce*.comp and masked_reduce*.comp.
enum class UnaryOp : uint32_t { Scale = 0, ReLU = 1, LeakyReLU = 2, GELU = 3, Sigmoid = 4,
                                HardSwish = 5, HardSigmoid = 6, Exp = 7, Log = 8 };
enum class BinaryOp : uint32_t { Add = 0, Sub = 1, Mul = 2, Div = 3 };
enum class ReduceOp : uint32_t { Sum = 0, Mean = 1, Max = 2 };

struct AdamStep {
  float lr = 1e-3f, beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f, weight_decay = 0.f;
  float bias_correction1 = 1.f, bias_correction2 = 1.f;  // 1 - beta^t
  bool decoupled = false;  // AdamW
};

class Kernels {
 public:
  struct ConvGeom {
    int64_t N, C, H, W, kh, kw, stride, pad, Ho, Wo;
    // Applied to the output by the forward kernels (conv2d's GEMM epilogue, depthwise_conv);
    // None whenever autograd records the op (its backward needs the pre-activation output).
    Activation act = Activation::None;
    float act_scale = 1.f;  // multiplies the activation's output
  };
  virtual ~Kernels() = default;
  // One virtual per entry of kernel_list.inc (the kernels' signatures and comments).
#define TL_KERNEL(name, params) virtual void name params = 0;
#define TL_KERNEL_OPTIONAL(name, params, cpu, vulkan) virtual bool name params;  // false
#include "kernel_list.inc"
#undef TL_KERNEL
#undef TL_KERNEL_OPTIONAL
};

// For the backends' override lists: TL_KERNEL_WHEN(1, x) is x, TL_KERNEL_WHEN(0, x) nothing.
#define TL_KERNEL_WHEN_0(...)
#define TL_KERNEL_WHEN_1(...) __VA_ARGS__
#define TL_KERNEL_WHEN(flag, ...) TL_KERNEL_WHEN_##flag(__VA_ARGS__)

Kernels& kernels_for(const Tensor& t);
Kernels& cpu_kernels();
Kernels& vulkan_kernels();

// GEMM in the tensors' dtype: fp32 through Backend::gemm (both backends), fp64 on the CPU
// through Eigen. Operands are views (their offsets are honoured).
void gemm(const GemmDesc& desc, const Tensor& a, const Tensor& b, const Tensor& c,
          const Tensor& bias = {});

// The activation and its scale as ops of their own (autograd records them), after a recorded
// GEMM or convolution whose kernel would otherwise have applied them in its epilogue.
Tensor activation_op(const Tensor& y, Activation act, float act_scale);

// Helpers for the ops.
Tensor empty_like(const Tensor& t);
Tensor empty_like(const Tensor& t, Shape shape, DType dtype);
Tensor zeros_like(const Tensor& t);
int normalize_axis(int axis, int rank);
void check_same_backend(const Tensor& a, const Tensor& b, const char* op);
void check_real(const Tensor& t, const char* op);

}  // namespace trafficloc::tensor::detail
