// Every op's backward against central finite differences, in fp64 on the CPU backend.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "op_cases.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"

namespace trafficloc::tensor::testing {
namespace {

std::vector<double> random_values(int64_t n, double scale, std::mt19937& rng, double offset = 0.0) {
  std::uniform_real_distribution<double> u(offset - scale, offset + scale);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& x : v) x = u(rng);
  return v;
}

class GradCheck : public ::testing::TestWithParam<OpCase> {};

TEST_P(GradCheck, BackwardMatchesCentralDifferences) {
  const OpCase& oc = GetParam();
  cpu::CpuBackend be(1);
  std::mt19937 rng(1234);
  std::vector<std::vector<double>> values;
  for (const Shape& s : oc.inputs) values.push_back(random_values(numel_of(s), oc.input_scale, rng, oc.input_offset));

  auto make_inputs = [&](bool grad) {
    std::vector<Tensor> xs;
    for (std::size_t i = 0; i < values.size(); ++i) {
      xs.push_back(Tensor::from_host(be, oc.inputs[i], std::span<const double>(values[i])));
      if (grad) xs.back().requires_grad_();
    }
    return xs;
  };

  // Objective: sum_j <w_j, out_j> with fixed random weights w_j.
  std::vector<Tensor> xs = make_inputs(true);
  std::vector<Tensor> outs = oc.run(xs);
  std::vector<std::vector<double>> weights;
  std::vector<std::pair<Tensor, Tensor>> seeds;
  for (const Tensor& o : outs) {
    ASSERT_TRUE(o.requires_grad()) << oc.name << ": output not recorded";
    weights.push_back(random_values(o.numel(), 1.0, rng));
    seeds.push_back({o, Tensor::from_host(be, o.shape(), std::span<const double>(weights.back()))});
  }
  backward(seeds);
  EXPECT_EQ(tape_size(), 0u);

  auto objective = [&]() {
    NoGradGuard ng;
    std::vector<Tensor> o = oc.run(make_inputs(false));
    double L = 0;
    for (std::size_t j = 0; j < o.size(); ++j) {
      const std::vector<double> h = o[j].to_host_f64();
      for (std::size_t e = 0; e < h.size(); ++e) L += weights[j][e] * h[e];
    }
    return L;
  };

  const double h = 1e-6;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const Tensor g = xs[i].grad();
    ASSERT_TRUE(g.defined()) << oc.name << ": no gradient for input " << i;
    const std::vector<double> analytic = g.to_host_f64();
    ASSERT_EQ(analytic.size(), values[i].size());
    for (std::size_t e = 0; e < values[i].size(); ++e) {
      const double x0 = values[i][e];
      values[i][e] = x0 + h;
      const double lp = objective();
      values[i][e] = x0 - h;
      const double lm = objective();
      values[i][e] = x0;
      const double numeric = (lp - lm) / (2 * h);
      EXPECT_NEAR(analytic[e], numeric, 1e-6 + 1e-5 * std::abs(numeric))
          << oc.name << " input " << i << " element " << e;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Ops, GradCheck, ::testing::ValuesIn(op_cases()),
                         [](const ::testing::TestParamInfo<OpCase>& p) { return p.param.name; });

}  // namespace
}  // namespace trafficloc::tensor::testing
