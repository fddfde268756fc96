#pragma once
// The table of op cases shared by the finite-difference checks (CPU, fp64) and the
// Vulkan-vs-CPU checks: each case builds its outputs from its inputs with the public ops.
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::tensor::testing {

struct OpCase {
  std::string name;
  std::vector<Shape> inputs;
  std::function<std::vector<Tensor>(const std::vector<Tensor>&)> run;
  double input_scale = 1.0;  // inputs are uniform in [offset - scale, offset + scale]
  // Vulkan vs CPU (fp32): |vk - cpu| <= tol * max(1, max |cpu|) per tensor.
  double vulkan_tol = 2e-5;
  double input_offset = 0.0;  // e.g. positive inputs for log and denominators
};

std::vector<OpCase> op_cases();

// gtest prints a parameter with this (the name instead of the object's bytes).
inline void PrintTo(const OpCase& c, std::ostream* os) { *os << c.name; }

}  // namespace trafficloc::tensor::testing
