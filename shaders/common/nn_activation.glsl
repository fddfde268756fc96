// Activation functions and their derivatives; op codes match UnaryOp in src/tensor/kernels.hpp.
#ifndef NN_ACTIVATION_GLSL
#define NN_ACTIVATION_GLSL
const uint OP_SCALE = 0u, OP_RELU = 1u, OP_LEAKY = 2u, OP_GELU = 3u, OP_SIGMOID = 4u,
           OP_HSWISH = 5u, OP_HSIGMOID = 6u, OP_EXP = 7u, OP_LOG = 8u;

// tanh that stays finite for large arguments on every implementation.
float safe_tanh(float u) { return tanh(clamp(u, -15.0, 15.0)); }

// Hard swish (MobileNetV3), shared with the GEMM epilogue and the depthwise kernel.
float hard_swish(float x) { return x * clamp(x + 3.0, 0.0, 6.0) / 6.0; }

float act_forward(uint op, float a, float x) {
  if (op == OP_SCALE) return a * x;
  if (op == OP_RELU) return max(x, 0.0);
  if (op == OP_LEAKY) return x > 0.0 ? x : a * x;
  if (op == OP_GELU) return 0.5 * x * (1.0 + safe_tanh(0.7978845608028654 * (x + 0.044715 * x * x * x)));
  if (op == OP_SIGMOID) return 1.0 / (1.0 + exp(-x));
  if (op == OP_HSWISH) return hard_swish(x);
  if (op == OP_EXP) return exp(x);
  if (op == OP_LOG) return log(x);
  return clamp(x + 3.0, 0.0, 6.0) / 6.0;  // OP_HSIGMOID
}

float act_derivative(uint op, float a, float x) {
  if (op == OP_SCALE) return a;
  if (op == OP_RELU) return x > 0.0 ? 1.0 : 0.0;
  if (op == OP_LEAKY) return x > 0.0 ? 1.0 : a;
  if (op == OP_GELU) {
    const float k0 = 0.7978845608028654, k1 = 0.044715;
    float t = safe_tanh(k0 * (x + k1 * x * x * x));
    return 0.5 * (1.0 + t) + 0.5 * x * (1.0 - t * t) * k0 * (1.0 + 3.0 * k1 * x * x);
  }
  if (op == OP_SIGMOID) { float s = 1.0 / (1.0 + exp(-x)); return s * (1.0 - s); }
  if (op == OP_HSWISH) return x < -3.0 ? 0.0 : (x > 3.0 ? 1.0 : (2.0 * x + 3.0) / 6.0);
  if (op == OP_EXP) return exp(x);
  if (op == OP_LOG) return 1.0 / x;
  return (x > -3.0 && x < 3.0) ? 1.0 / 6.0 : 0.0;  // OP_HSIGMOID
}
#endif
