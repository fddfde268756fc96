// Device profiles: the caps they apply, and the runtime under them on lavapipe: workgroup sizes
// chosen from the capped limits, and clear refusals where a kernel would need more than the
// device offers (descriptor counts, storage-buffer range, workgroup size).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "trafficloc/vk/device_profile.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::vk {
namespace {

DeviceInfo generous_device() {
  DeviceInfo d;
  d.name = "generous";
  d.max_workgroup_invocations = 1024;
  for (int i = 0; i < 3; ++i) d.max_workgroup_size[i] = 1024, d.max_workgroup_count[i] = 1u << 31;
  d.max_shared_memory_bytes = 65536;
  d.max_push_constants_bytes = 256;
  d.max_storage_buffer_range = uint64_t(1) << 32;
  d.max_texel_buffer_elements = uint64_t(1) << 27;
  d.max_storage_buffers_per_stage = 1u << 20;
  d.max_sampled_per_stage = 1u << 20;
  d.max_resources_per_stage = 1u << 20;
  d.min_storage_buffer_offset_alignment = 4;
  d.min_texel_buffer_offset_alignment = 16;
  d.max_memory_allocation_size = uint64_t(1) << 34;
  d.shader_float16 = d.storage_buffer_16bit = true;
  return d;
}

TEST(DeviceProfile, MinimumCapsEveryLimitToTheSpecificationsRequiredValue) {
  const DeviceInfo d = apply_profile(generous_device(), find_device_profile("vulkan-minimum"));
  EXPECT_EQ(d.profile, "vulkan-minimum");
  EXPECT_EQ(d.max_workgroup_invocations, 128u);
  EXPECT_EQ(d.max_workgroup_size[0], 128u);
  EXPECT_EQ(d.max_workgroup_size[1], 128u);
  EXPECT_EQ(d.max_workgroup_size[2], 64u);
  EXPECT_EQ(d.max_workgroup_count[0], 65535u);
  EXPECT_EQ(d.max_shared_memory_bytes, 16384u);
  EXPECT_EQ(d.max_push_constants_bytes, 128u);
  EXPECT_EQ(d.max_storage_buffer_range, uint64_t(1) << 27);
  EXPECT_EQ(d.max_texel_buffer_elements, 65536u);
  EXPECT_EQ(d.max_storage_buffers_per_stage, 4u);
  EXPECT_EQ(d.max_sampled_per_stage, 16u);
  EXPECT_EQ(d.max_resources_per_stage, 128u);
  EXPECT_EQ(d.min_storage_buffer_offset_alignment, 256u);  // raised, not capped
  EXPECT_EQ(d.min_texel_buffer_offset_alignment, 256u);
  EXPECT_EQ(d.max_memory_allocation_size, uint64_t(1) << 30);
  EXPECT_FALSE(d.shader_float16);
  EXPECT_FALSE(d.storage_buffer_16bit);
}

TEST(DeviceProfile, NeverRaisesALimitNorLowersAnAlignment) {
  DeviceInfo weak = generous_device();
  weak.max_workgroup_invocations = 64;
  weak.max_storage_buffers_per_stage = 2;
  weak.min_storage_buffer_offset_alignment = 512;
  weak.shader_float16 = false;
  for (const DeviceProfile& p : device_profiles()) {
    const DeviceInfo d = apply_profile(weak, p);
    EXPECT_EQ(d.max_workgroup_invocations, 64u) << p.name;
    EXPECT_EQ(d.max_storage_buffers_per_stage, 2u) << p.name;
    EXPECT_EQ(d.min_storage_buffer_offset_alignment, 512u) << p.name;
    EXPECT_FALSE(d.shader_float16) << p.name;
  }
}

TEST(DeviceProfile, EveryProfileIsWithinTheLegalRangeAndUnknownNamesAreRefused) {
  ASSERT_FALSE(device_profiles().empty());
  EXPECT_EQ(device_profiles().front().name, "vulkan-minimum");
  const DeviceProfile& minimum = device_profiles().front();
  for (const DeviceProfile& p : device_profiles()) {
    EXPECT_FALSE(p.description.empty()) << p.name;
    // A profile stands for a real device, so it cannot be below what every device offers
    // (0: the limit is left to the device).
    auto at_least = [&](uint64_t value, uint64_t required, const char* what) {
      if (value != 0) EXPECT_GE(value, required) << p.name << ": " << what;
    };
    at_least(p.max_workgroup_invocations, minimum.max_workgroup_invocations, "invocations");
    for (int i = 0; i < 3; ++i) at_least(p.max_workgroup_size[i], minimum.max_workgroup_size[i], "workgroup size");
    at_least(p.max_shared_memory_bytes, minimum.max_shared_memory_bytes, "shared memory");
    at_least(p.max_storage_buffers_per_stage, minimum.max_storage_buffers_per_stage, "storage buffers");
    at_least(p.max_storage_buffer_range, minimum.max_storage_buffer_range, "storage range");
    at_least(p.max_texel_buffer_elements, minimum.max_texel_buffer_elements, "texel elements");
    at_least(p.max_memory_allocation_size, minimum.max_memory_allocation_size, "allocation size");
    EXPECT_LE(p.min_storage_buffer_offset_alignment, minimum.min_storage_buffer_offset_alignment) << p.name;
    EXPECT_LE(p.min_texel_buffer_offset_alignment, minimum.min_texel_buffer_offset_alignment) << p.name;
  }
  try {
    find_device_profile("no-such-gpu");
    FAIL() << "expected an error";
  } catch (const VulkanError& e) {
    EXPECT_NE(std::string(e.what()).find("vulkan-minimum"), std::string::npos) << e.what();
  }
}

ContextOptions with_profile(const DeviceProfile& p) {
  ContextOptions o;
  o.profile = p;
  return o;
}

struct UnaryPush {
  uint32_t n, x_off, y_off;
  float alpha;
};

TEST(DeviceProfile, OneDimensionalKernelsTakeTheirWorkgroupSizeFromTheLimits) {
  VulkanBackend be(with_profile(find_device_profile("vulkan-minimum")));
  Context& ctx = be.context();
  EXPECT_EQ(ctx.local_size(256), 128u);
  EXPECT_EQ(ctx.local_size(64), 64u);
  const uint32_t n = 1000;
  std::vector<float> x(n);
  std::iota(x.begin(), x.end(), 1.f);
  auto X = be.allocate(n * 4), Y = be.allocate(n * 4);
  be.upload(X, x.data(), n * 4);
  const UnaryPush push{n, 0, 0, 2.f};
  const uint32_t size = ctx.local_size(256);
  ctx.dispatch(Kernel{"nn/unary", {0u}, size}, {in(BufferSlice(X)), out(BufferSlice(Y))}, push, (n + size - 1) / size);
  std::vector<float> y(n);
  be.download(Y, y.data(), n * 4);
  for (uint32_t i = 0; i < n; ++i) ASSERT_FLOAT_EQ(y[i], 2.f * x[i]) << i;
  // More than the device allows, or none at all for a shader that needs one: refused.
  EXPECT_THROW(ctx.dispatch(Kernel{"nn/unary", {0u}, 256}, {in(BufferSlice(X)), out(BufferSlice(Y))}, push, 4), Error);
  EXPECT_THROW(ctx.dispatch(Kernel{"nn/unary", {0u}}, {in(BufferSlice(X)), out(BufferSlice(Y))}, push, 4), VulkanError);
  be.finish();
}

TEST(DeviceProfile, RefusesMoreStorageBuffersThanAStageMayBind) {
  DeviceProfile two = find_device_profile("vulkan-minimum");
  two.name = "two-buffers";
  two.max_storage_buffers_per_stage = 2;
  VulkanBackend be(with_profile(two));
  auto A = be.allocate(64);
  const UnaryPush push{4, 0, 0, 1.f};
  EXPECT_NO_THROW(be.context().dispatch(Kernel{"nn/unary", {0u}, 64}, {in(BufferSlice(A)), out(BufferSlice(A))}, push, 1));
  try {
    be.context().dispatch(Kernel{"nn/binary", {0u}, 64}, {in(BufferSlice(A)), in(BufferSlice(A)), out(BufferSlice(A))},
                          UnaryPush{}, 1);
    FAIL() << "expected an error";
  } catch (const VulkanError& e) {
    EXPECT_NE(std::string(e.what()).find("3 storage buffers"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("two-buffers"), std::string::npos) << e.what();
  }
  be.finish();
}

TEST(DeviceProfile, RefusesABindingOrGemmOperandLargerThanTheStorageRange) {
  DeviceProfile small = find_device_profile("vulkan-minimum");
  small.name = "one-mib-range";
  small.max_storage_buffer_range = 1 << 20;
  VulkanBackend be(with_profile(small));
  auto big = be.allocate(std::size_t(2) << 20);
  const UnaryPush push{4, 0, 0, 1.f};
  // Bound to the end of the buffer: only the data at the offset is needed, so it is clamped.
  EXPECT_NO_THROW(be.context().dispatch(Kernel{"nn/unary", {0u}, 64}, {in(BufferSlice(big)), out(BufferSlice(big))},
                                        push, 1));
  // An explicit range is what the kernel reads: refused, not bound short.
  EXPECT_THROW(be.context().dispatch(Kernel{"nn/unary", {0u}, 64},
                                     {in(BufferSlice(big), std::size_t(2) << 20), out(BufferSlice(big), 64)}, push, 1),
               VulkanError);
  // A GEMM whose C spans 1.5 MiB cannot run in one dispatch on this device.
  GemmDesc d{.M = 768, .N = 512, .K = 4};
  auto a = be.allocate(768 * 4 * 4), b = be.allocate(4 * 512 * 4);
  try {
    be.gemm(d, a, b, big);
    FAIL() << "expected an error";
  } catch (const VulkanError& e) {
    EXPECT_NE(std::string(e.what()).find("storage-buffer range"), std::string::npos) << e.what();
  }
  GemmDesc fits{.M = 64, .N = 512, .K = 4};
  EXPECT_NO_THROW(be.gemm(fits, a, b, big));
  be.finish();
}

TEST(DeviceProfile, RefusesAnAllocationAboveTheLargestTheDeviceAllows) {
  DeviceProfile small = find_device_profile("vulkan-minimum");
  small.max_memory_allocation_size = 1 << 20;
  VulkanBackend be(with_profile(small));
  EXPECT_NO_THROW(be.allocate(1 << 20));
  EXPECT_THROW(be.allocate((1 << 20) + 4), VulkanError);
}

TEST(DeviceProfile, ChosenByNameOrEnvironment) {
  ContextOptions o;
  o.device_profile = "vulkan-minimum";
  EXPECT_EQ(Context(o).device().profile, "vulkan-minimum");
  o.device_profile = "none";
  EXPECT_EQ(Context(o).device().profile, "");
  o.device_profile = "no-such-gpu";
  EXPECT_THROW(Context{o}, VulkanError);
}

}  // namespace
}  // namespace trafficloc::vk
