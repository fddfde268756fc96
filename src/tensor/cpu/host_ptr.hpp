#pragma once
// Typed host pointers into CPU tensors and a dtype switch for the templated CPU kernels.
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/parallel_for.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor::cpu {

using trafficloc::cpu::grain_for;
using trafficloc::cpu::parallel_for;
using trafficloc::cpu::parallel_for_each;

template <class T>
T* ptr(const Tensor& t) {
  if (!t.defined()) return nullptr;
  void* base = t.buffer()->host_data();
  TL_CHECK(base != nullptr, "cpu kernels: tensor memory is not host-visible");
  return reinterpret_cast<T*>(static_cast<char*>(base)) + t.offset();
}

// Threads of the CPU backend the tensor lives on (its --threads setting).
int threads_of(const Tensor& t);

// Calls f(T{}) with T = double for f64 tensors and T = float otherwise.
template <class F>
void real_dispatch(const Tensor& t, F&& f) {
  if (t.dtype() == DType::F64) f(double{});
  else f(float{});
}

}  // namespace trafficloc::tensor::cpu

