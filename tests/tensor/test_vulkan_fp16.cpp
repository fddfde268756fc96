// fp16 storage on Vulkan (DType::F16, the ".f16" shader builds) against the CPU backend in fp32:
// every op of the table forward on inputs already rounded to fp16, so that the only difference
// is the rounding of stored results; GEMM in both variants; conversions and fills; and the
// refusal on a device without 16-bit storage buffers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "op_cases.hpp"
#include "trafficloc/core/half.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/matmul.hpp"
#include "vulkan_fixture.hpp"

namespace trafficloc::tensor::testing {
namespace {

float rounded(float v) { return half_to_float(float_to_half(v)); }

std::vector<float> rounded_uniform(std::size_t n, float lo, float hi, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = rounded(u(rng));
  return v;
}

// |got - want| <= tol * max(1, max |want|), per tensor.
void expect_close(const std::vector<float>& got, const std::vector<float>& want, double tol, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  double mag = 1.0;
  for (float w : want) mag = std::max(mag, double(std::abs(w)));
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_TRUE(std::isfinite(got[i])) << what << " element " << i;
    ASSERT_NEAR(got[i], want[i], tol * mag) << what << " element " << i;
  }
}

std::vector<std::vector<float>> forward(Backend& be, DType dtype, const OpCase& oc,
                                        const std::vector<std::vector<float>>& inputs) {
  NoGradGuard no_grad;
  std::vector<Tensor> xs;
  for (std::size_t i = 0; i < inputs.size(); ++i)
    xs.push_back(Tensor::from_host_as(be, oc.inputs[i], std::span<const float>(inputs[i]), dtype));
  std::vector<std::vector<float>> out;
  for (const Tensor& o : oc.run(xs)) {
    EXPECT_EQ(o.dtype(), dtype) << oc.name << ": the output's dtype follows the inputs'";
    out.push_back(o.to_host());
  }
  return out;
}

class Fp16VsCpu : public ::testing::TestWithParam<OpCase> {};

// Each stored intermediate and output is rounded to 11 significant bits (relative 2^-11); the
// cases chain a few ops, and reductions and normalisations amplify the inputs' rounding.
TEST_P(Fp16VsCpu, ForwardAgreesWithinTheRoundingOfItsStores) {
  const OpCase& oc = GetParam();
  ASSERT_TRUE(shared_vulkan().supports_f16_storage()) << "lavapipe offers storageBuffer16BitAccess";
  std::mt19937 rng(41);
  std::vector<std::vector<float>> inputs;
  for (const Shape& s : oc.inputs)
    inputs.push_back(rounded_uniform(std::size_t(numel_of(s)), float(oc.input_offset - oc.input_scale),
                                     float(oc.input_offset + oc.input_scale), rng));
  cpu::CpuBackend cpu_be(1);
  const auto want = forward(cpu_be, DType::F32, oc, inputs);
  const auto got = forward(shared_vulkan(), DType::F16, oc, inputs);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t j = 0; j < want.size(); ++j)
    expect_close(got[j], want[j], std::max(oc.vulkan_tol, 1e-2), oc.name + " output " + std::to_string(j));
}

INSTANTIATE_TEST_SUITE_P(Ops, Fp16VsCpu, ::testing::ValuesIn(op_cases()),
                         [](const ::testing::TestParamInfo<OpCase>& p) { return p.param.name; });

TEST(Fp16Storage, UploadsRoundToNearestAndDownloadsExactly) {
  vk::VulkanBackend& be = shared_vulkan();
  const std::vector<float> v{0.f, 1.f, -2.5f, 1.f + 0x1p-11f, 65504.f, 1e-8f, 3.14159265f};
  const Tensor t = Tensor::from_host_as(be, {int64_t(v.size())}, std::span<const float>(v), DType::F16);
  EXPECT_EQ(t.dtype(), DType::F16);
  EXPECT_EQ(t.bytes(), 2 * v.size());
  const std::vector<float> back = t.to_host();
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(back[i], rounded(v[i])) << i;
  // f16 -> f32 on the device's backend and on the CPU, and back.
  EXPECT_EQ(t.to(be, DType::F32).to_host(), back);
  cpu::CpuBackend cpu_be(1);
  EXPECT_EQ(t.to(cpu_be, DType::F32).to_host(), back);
  EXPECT_EQ(
      Tensor::from_host(cpu_be, {int64_t(back.size())}, std::span<const float>(back)).to(be, DType::F16).to_host(),
      back);
}

// The device-side conversion the network's f32 heads read their fp16 inputs through.
TEST(Fp16Storage, CastConvertsOnTheDeviceBothWays) {
  vk::VulkanBackend& be = shared_vulkan();
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-3.f, 3.f);
  for (int64_t n : {1, 7, 1000}) {
    std::vector<float> v(std::size_t(n) + 3);
    for (float& x : v) x = u(rng);
    const Tensor f32 = Tensor::from_host(be, {n + 3}, std::span<const float>(v)).rows(3, n + 3);  // offset 3
    const Tensor h = cast(f32, DType::F16);
    ASSERT_EQ(h.dtype(), DType::F16);
    std::vector<float> want(v.begin() + 3, v.end());
    for (float& x : want) x = rounded(x);
    EXPECT_EQ(h.to_host(), want) << n << " elements narrowed";
    const Tensor wide = cast(h.rows(n / 2, n), DType::F32);  // an odd offset into the halves
    ASSERT_EQ(wide.dtype(), DType::F32);
    EXPECT_EQ(wide.to_host(), std::vector<float>(want.begin() + n / 2, want.end())) << n << " elements widened";
  }
  const Tensor h = Tensor::full(be, {3}, 1.0, DType::F16);
  EXPECT_EQ(cast(h, DType::F16).buffer(), h.buffer());
  EXPECT_THROW(cast(h, DType::F64), Error) << "Vulkan has no f64";
}

TEST(Fp16Storage, FillsOfAnyLength) {
  vk::VulkanBackend& be = shared_vulkan();
  // Even lengths use the 4-byte fill command, odd ones (a half word left over) the host.
  for (int64_t n : {1, 5, 6, 27, 1024})
    for (double value : {0.0, -1.0, 0.333})
      EXPECT_EQ(Tensor::full(be, {n}, value, DType::F16).to_host(),
                std::vector<float>(std::size_t(n), rounded(float(value))))
          << n << " elements of " << value;
}

TEST(Fp16Storage, GemmVariantsAgreeWithTheCpu) {
  cpu::CpuBackend cpu_be(1);
  vk::VulkanBackend& be = shared_vulkan();
  std::mt19937 rng(5);
  struct Case {
    int64_t M, K, N;
    bool ta, tb;
  };
  // Multiples of 4 (operands read in place) and odd sizes (packed), both transposes.
  for (const Case& c : {Case{16, 32, 24, false, false}, Case{7, 13, 5, false, false}, Case{9, 6, 11, true, false},
                        Case{12, 20, 8, false, true}, Case{5, 3, 17, true, true}}) {
    const auto a = rounded_uniform(std::size_t(c.M * c.K), -1.f, 1.f, rng);
    const auto b = rounded_uniform(std::size_t(c.K * c.N), -1.f, 1.f, rng);
    const Shape sa = c.ta ? Shape{c.K, c.M} : Shape{c.M, c.K}, sb = c.tb ? Shape{c.N, c.K} : Shape{c.K, c.N};
    NoGradGuard no_grad;
    const std::vector<float> want = matmul(Tensor::from_host(cpu_be, sa, std::span<const float>(a)),
                                           Tensor::from_host(cpu_be, sb, std::span<const float>(b)), c.ta, c.tb)
                                        .to_host();
    for (vk::GemmVariant v : {vk::GemmVariant::Texel, vk::GemmVariant::Storage}) {
      be.set_gemm_variant(v);
      const Tensor y = matmul(Tensor::from_host_as(be, sa, std::span<const float>(a), DType::F16),
                              Tensor::from_host_as(be, sb, std::span<const float>(b), DType::F16), c.ta, c.tb);
      EXPECT_EQ(y.dtype(), DType::F16);
      expect_close(y.to_host(), want, 2e-3,
                   std::to_string(c.M) + "x" + std::to_string(c.K) + "x" + std::to_string(c.N) +
                       (v == vk::GemmVariant::Texel ? " texel" : " storage"));
    }
    be.set_gemm_variant(vk::GemmVariant::Auto);
  }
}

TEST(Fp16Storage, RefusedWhereTheDeviceHasNo16BitStorage) {
  vk::ContextOptions o;
  o.device_profile = "vulkan-minimum";
  vk::VulkanBackend minimum(o);
  EXPECT_FALSE(minimum.supports_f16_storage());
  try {
    Tensor::zeros(minimum, {4}, DType::F16);
    FAIL() << "an f16 tensor was created on a device without 16-bit storage";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("16-bit storage"), std::string::npos) << e.what();
  }
  cpu::CpuBackend cpu_be(1);
  EXPECT_THROW(Tensor::zeros(cpu_be, {4}, DType::F16), Error);
}

}  // namespace
}  // namespace trafficloc::tensor::testing
