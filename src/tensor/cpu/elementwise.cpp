// CPU kernels: fill, copies, unary and binary elementwise ops, Adam.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "cpu_kernels.hpp"
#include "host_ptr.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"

namespace trafficloc::tensor::cpu {

namespace {

constexpr int64_t kParallelMin = 1 << 15;  // below this, threads cost more than they save

template <class T>
T unary_forward(UnaryOp op, T a, T x) {
  switch (op) {
    case UnaryOp::Scale:
      return a * x;
    case UnaryOp::ReLU:
      return x > T(0) ? x : T(0);
    case UnaryOp::LeakyReLU:
      return x > T(0) ? x : a * x;
    case UnaryOp::GELU: {
      const T u = T(0.7978845608028654) * (x + T(0.044715) * x * x * x);
      return T(0.5) * x * (T(1) + std::tanh(u));
    }
    case UnaryOp::Sigmoid:
      return T(1) / (T(1) + std::exp(-x));
    case UnaryOp::HardSwish:
      return hard_swish_value(x);
    case UnaryOp::HardSigmoid:
      return std::min(std::max(x + T(3), T(0)), T(6)) / T(6);
    case UnaryOp::Exp:
      return std::exp(x);
    case UnaryOp::Log:
      return std::log(x);
  }
  return x;
}

template <class T>
T unary_derivative(UnaryOp op, T a, T x) {
  switch (op) {
    case UnaryOp::Scale:
      return a;
    case UnaryOp::ReLU:
      return x > T(0) ? T(1) : T(0);
    case UnaryOp::LeakyReLU:
      return x > T(0) ? T(1) : a;
    case UnaryOp::GELU: {
      const T k0 = T(0.7978845608028654), k1 = T(0.044715);
      const T t = std::tanh(k0 * (x + k1 * x * x * x));
      return T(0.5) * (T(1) + t) + T(0.5) * x * (T(1) - t * t) * k0 * (T(1) + T(3) * k1 * x * x);
    }
    case UnaryOp::Sigmoid: {
      const T s = T(1) / (T(1) + std::exp(-x));
      return s * (T(1) - s);
    }
    case UnaryOp::HardSwish:
      return x < T(-3) ? T(0) : (x > T(3) ? T(1) : (T(2) * x + T(3)) / T(6));
    case UnaryOp::HardSigmoid:
      return (x > T(-3) && x < T(3)) ? T(1) / T(6) : T(0);
    case UnaryOp::Exp:
      return std::exp(x);
    case UnaryOp::Log:
      return T(1) / x;
  }
  return T(1);
}

}  // namespace

void CpuKernels::fill(const Tensor& y, double value) {
  const int64_t n = y.numel();
  if (y.dtype() == DType::I32) {
    int32_t* p = ptr<int32_t>(y);
    for (int64_t i = 0; i < n; ++i) p[i] = static_cast<int32_t>(value);
    return;
  }
  real_dispatch(y, [&](auto tag_) {
    using T = decltype(tag_);
    T* p = ptr<T>(y);
    for (int64_t i = 0; i < n; ++i) p[i] = static_cast<T>(value);
  });
}

void CpuKernels::copy2d(const Tensor& src, int64_t src_ld, const Tensor& dst, int64_t dst_ld, int64_t rows,
                        int64_t cols) {
  const std::size_t es = src.element_bytes();
  const char* s = reinterpret_cast<const char*>(src.buffer()->host_data()) + src.offset() * es;
  char* d = reinterpret_cast<char*>(dst.buffer()->host_data()) + dst.offset() * es;
  for (int64_t r = 0; r < rows; ++r)
    std::memcpy(d + r * dst_ld * es, s + r * src_ld * es, static_cast<std::size_t>(cols) * es);
}

void CpuKernels::convert(const Tensor& x, const Tensor& y) {
  const int64_t n = x.numel();
  real_dispatch(x, [&](auto from_) {
    real_dispatch(y, [&](auto to_) {
      using From = decltype(from_);
      using To = decltype(to_);
      const From* px = ptr<From>(x);
      To* py = ptr<To>(y);
      for (int64_t i = 0; i < n; ++i) py[i] = static_cast<To>(px[i]);
    });
  });
}

void CpuKernels::unary(UnaryOp op, float alpha, const Tensor& x, const Tensor& y) {
  const int nt = threads_of(x);
  const int64_t n = x.numel();
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    T* py = ptr<T>(y);
    const T a = static_cast<T>(alpha);
    parallel_for(nt, n, kParallelMin, [&](int64_t i_begin, int64_t i_end) {
      for (int64_t i = i_begin; i < i_end; ++i) py[i] = unary_forward<T>(op, a, px[i]);
    });
  });
}

void CpuKernels::unary_backward(UnaryOp op, float alpha, const Tensor& x, const Tensor& gy, const Tensor& gx) {
  const int nt = threads_of(x);
  const int64_t n = x.numel();
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    const T* pg = ptr<T>(gy);
    T* po = ptr<T>(gx);
    const T a = static_cast<T>(alpha);
    parallel_for(nt, n, kParallelMin, [&](int64_t i_begin, int64_t i_end) {
      for (int64_t i = i_begin; i < i_end; ++i) po[i] = pg[i] * unary_derivative<T>(op, a, px[i]);
    });
  });
}

void CpuKernels::binary(BinaryOp op, const Tensor& a, const Tensor& b, const Tensor& y) {
  const int nt = threads_of(a);
  const int64_t n = a.numel(), nb = b.numel();
  real_dispatch(a, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pa = ptr<T>(a);
    const T* pb = ptr<T>(b);
    T* py = ptr<T>(y);
    parallel_for(nt, n, kParallelMin, [&](int64_t i_begin, int64_t i_end) {
      for (int64_t i = i_begin; i < i_end; ++i) {
        const T bv = pb[nb == n ? i : i % nb];
        switch (op) {
          case BinaryOp::Add:
            py[i] = pa[i] + bv;
            break;
          case BinaryOp::Sub:
            py[i] = pa[i] - bv;
            break;
          case BinaryOp::Mul:
            py[i] = pa[i] * bv;
            break;
          case BinaryOp::Div:
            py[i] = pa[i] / bv;
            break;
        }
      }
    });
  });
}

void CpuKernels::adam(const Tensor& param, const Tensor& grad, const Tensor& m, const Tensor& v, const AdamStep& s) {
  const int nt = threads_of(param);
  const int64_t n = param.numel();
  real_dispatch(param, [&](auto tag_) {
    using T = decltype(tag_);
    T* p = ptr<T>(param);
    const T* g = ptr<T>(grad);
    T* pm = ptr<T>(m);
    T* pv = ptr<T>(v);
    parallel_for(nt, n, kParallelMin, [&](int64_t i_begin, int64_t i_end) {
      for (int64_t i = i_begin; i < i_end; ++i) {
        T gi = g[i];
        if (!s.decoupled && s.weight_decay != 0.f) gi += T(s.weight_decay) * p[i];
        pm[i] = T(s.beta1) * pm[i] + T(1 - s.beta1) * gi;
        pv[i] = T(s.beta2) * pv[i] + T(1 - s.beta2) * gi * gi;
        const T mhat = pm[i] / T(s.bias_correction1);
        const T vhat = pv[i] / T(s.bias_correction2);
        T update = mhat / (std::sqrt(vhat) + T(s.eps));
        if (s.decoupled) update += T(s.weight_decay) * p[i];
        p[i] -= T(s.lr) * update;
      }
    });
  });
}

int threads_of(const Tensor& t) {
  auto* be = dynamic_cast<const trafficloc::cpu::CpuBackend*>(&t.backend());
  TL_CHECK(be != nullptr, "cpu kernels: tensor is not on the CPU backend");
  return std::max(1, be->threads());
}

detail::Kernels& cpu_kernels_instance() {
  static CpuKernels k;
  return k;
}

}  // namespace trafficloc::tensor::cpu

namespace trafficloc::tensor::detail {
Kernels& cpu_kernels() { return cpu::cpu_kernels_instance(); }
}  // namespace trafficloc::tensor::detail
