// The Vulkan runtime on lavapipe under the validation layer: buffers, batching and barriers,
// the staging path, profiling, the validation messenger, device selection errors.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <fstream>
#include <nlohmann/json.hpp>
#include <cstring>
#include <numeric>
#include <set>

#include "trafficloc/vk/shader_registry.hpp"
#include "trafficloc/vk/validation.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"
#include "vk/context_impl.hpp"
#include "vk/loader.hpp"

namespace trafficloc::vk {
namespace {

std::vector<float> iota_floats(size_t n, float start = 0.f) {
  std::vector<float> v(n);
  std::iota(v.begin(), v.end(), start);
  return v;
}

class RuntimeTest : public testing::TestWithParam<bool> {};  // param: force the staging path

TEST_P(RuntimeTest, BufferRoundTrips) {
  ContextOptions o;
  o.force_staging = GetParam();
  VulkanBackend be(o);
  EXPECT_EQ(be.context().unified_memory(), !GetParam());
  for (size_t n : {1u, 3u, 1000u, 262147u}) {
    auto host = iota_floats(n, 0.5f);
    auto buf = be.allocate(n * 4 + 64);
    be.upload(BufferSlice(buf, 16), host.data(), n * 4);
    std::vector<float> back(n, -1.f);
    be.download(BufferSlice(buf, 16), back.data(), n * 4);
    EXPECT_EQ(back, host) << "n = " << n;
  }
  auto small = be.allocate(8);
  float x[4] = {};
  EXPECT_THROW(be.upload(small, x, 16), Error);
  EXPECT_THROW(be.download(BufferSlice(small, 4), x, 8), Error);
}

// 120 dispatches accumulate C += A * I in one command buffer: every one must see the previous
// one's result (automatic barriers), and exactly one submit must happen.
TEST_P(RuntimeTest, ManyDispatchesInOneSubmit) {
  ContextOptions o;
  o.force_staging = GetParam();
  VulkanBackend be(o);
  const int64_t n = 12;
  std::vector<float> a = iota_floats(size_t(n * n), 1.f), eye(size_t(n * n), 0.f), zero(size_t(n * n), 0.f);
  for (int64_t i = 0; i < n; ++i) eye[size_t(i * n + i)] = 1.f;
  auto A = be.allocate(a.size() * 4), I = be.allocate(eye.size() * 4), C = be.allocate(zero.size() * 4);
  be.upload(A, a.data(), a.size() * 4);
  be.upload(I, eye.data(), eye.size() * 4);
  be.upload(C, zero.data(), zero.size() * 4);
  be.finish();
  const uint64_t submits = be.context().submit_count();
  const uint64_t dispatches = be.context().dispatch_count();
  GemmDesc d{.M = n, .N = n, .K = n, .beta = 1.f};
  const int count = 120;
  for (int r = 0; r < count; ++r) be.gemm(d, A, I, C);
  std::vector<float> got(a.size());
  be.download(C, got.data(), got.size() * 4);
  EXPECT_EQ(be.context().submit_count() - submits, 1u);
  EXPECT_EQ(be.context().dispatch_count() - dispatches, uint64_t(count));
  EXPECT_GE(be.context().barrier_count(), uint64_t(count - 1));
  for (size_t i = 0; i < a.size(); ++i) ASSERT_FLOAT_EQ(got[i], count * a[i]) << i;
}

INSTANTIATE_TEST_SUITE_P(Memory, RuntimeTest, testing::Values(false, true),
                         [](const auto& info) { return info.param ? "staging" : "unified"; });

TEST(Runtime, IndependentDispatchesNeedNoBarrier) {
  VulkanBackend be;
  std::vector<float> a = iota_floats(64);
  auto A = be.allocate(256), B = be.allocate(256), C1 = be.allocate(256), C2 = be.allocate(256);
  be.upload(A, a.data(), 256);
  be.upload(B, a.data(), 256);
  be.finish();
  const uint64_t before = be.context().barrier_count();
  GemmDesc d{.M = 8, .N = 8, .K = 8};
  be.gemm(d, A, B, C1);
  be.gemm(d, A, B, C2);  // reads the same inputs, writes another buffer: no hazard
  be.finish();
  // At most the one barrier at the start of the command buffer (ordering after earlier submits).
  EXPECT_LE(be.context().barrier_count() - before, 1u);
}

TEST(Runtime, SubAllocatesFromBlocks) {
  VulkanBackend be;
  std::vector<BufferPtr> bufs;
  for (int i = 0; i < 200; ++i) bufs.push_back(be.allocate(4096));
  EXPECT_EQ(be.context().memory_reserved_bytes(), be.context().options().block_bytes);  // one block
  const size_t in_use = be.context().memory_in_use_bytes();
  EXPECT_GE(in_use, 200u * 4096);
  bufs.resize(100);
  EXPECT_LT(be.context().memory_in_use_bytes(), in_use);
}

// A host-signalled event that recorded work waits on: the device cannot finish that work before
// the host sets it, whatever the timing.
class HostGate {
 public:
  explicit HostGate(Context& ctx) : ctx_(ctx) {
    auto& I = ctx.impl();
    auto get = [&](const char* name) {
      auto f = api().vkGetInstanceProcAddr(I.instance->handle(), name);
      EXPECT_NE(f, nullptr) << name;
      return f;
    };
    create_ = reinterpret_cast<PFN_vkCreateEvent>(get("vkCreateEvent"));
    destroy_ = reinterpret_cast<PFN_vkDestroyEvent>(get("vkDestroyEvent"));
    set_ = reinterpret_cast<PFN_vkSetEvent>(get("vkSetEvent"));
    cmd_wait_ = reinterpret_cast<PFN_vkCmdWaitEvents>(get("vkCmdWaitEvents"));
    VkEventCreateInfo ci{};
    ci.sType = VK_STRUCTURE_TYPE_EVENT_CREATE_INFO;
    EXPECT_EQ(create_(I.device, &ci, nullptr, &event_), VK_SUCCESS);
  }
  ~HostGate() {
    open();  // never leave the device waiting
    ctx_.finish();
    destroy_(ctx_.impl().device, event_, nullptr);
  }
  // Records, into the batch being recorded, a wait until open() is called.
  void record_wait() {
    Batch& b = ctx_.impl().batch();
    VkMemoryBarrier mb{};
    mb.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
    mb.srcAccessMask = VK_ACCESS_HOST_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    cmd_wait_(b.cmd, 1, &event_, VK_PIPELINE_STAGE_HOST_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 1,
              &mb, 0, nullptr, 0, nullptr);
    b.empty = false;
  }
  void open() {
    if (!opened_) EXPECT_EQ(set_(ctx_.impl().device, event_), VK_SUCCESS);
    opened_ = true;
  }

 private:
  Context& ctx_;
  PFN_vkCreateEvent create_ = nullptr;
  PFN_vkDestroyEvent destroy_ = nullptr;
  PFN_vkSetEvent set_ = nullptr;
  PFN_vkCmdWaitEvents cmd_wait_ = nullptr;
  VkEvent event_ = VK_NULL_HANDLE;
  bool opened_ = false;
};

TEST(Runtime, FlushReturnsBeforeTheDeviceFinishes) {
  // The submitted GEMM waits on an event only the host sets, after flush() has returned: a
  // flush() that waited for its work would never return (the watchdog below turns that into a
  // failure instead of a hang), and done() must say "not yet" until the host opens the gate.
  VulkanBackend be;
  const int64_t n = 64;
  std::vector<float> a = iota_floats(size_t(n * n));
  std::vector<float> eye(size_t(n * n), 0.f);
  for (int64_t i = 0; i < n; ++i) eye[size_t(i * n + i)] = 1.f;
  auto A = be.allocate(a.size() * 4), I = be.allocate(eye.size() * 4), C = be.allocate(a.size() * 4);
  be.upload(A, a.data(), a.size() * 4);
  be.upload(I, eye.data(), eye.size() * 4);
  be.finish();
  HostGate gate(be.context());
  gate.record_wait();
  be.gemm({.M = n, .N = n, .K = n}, A, I, C);
  std::future<Ticket> flushed = std::async(std::launch::async, [&] { return be.context().flush(); });
  const bool returned = flushed.wait_for(std::chrono::seconds(60)) == std::future_status::ready;
  EXPECT_TRUE(returned) << "flush() blocked until the device finished";
  if (!returned) {
    gate.open();
    flushed.wait();
    return;
  }
  const Ticket t = flushed.get();
  EXPECT_GT(t, 0u);
  EXPECT_FALSE(be.context().done(t)) << "the device ran past an event the host has not set";
  EXPECT_FALSE(be.context().done(t)) << "done() must not wait either";
  gate.open();
  be.context().wait(t);
  EXPECT_TRUE(be.context().done(t));
  std::vector<float> got(a.size());
  be.download(C, got.data(), got.size() * 4);
  EXPECT_EQ(got, a);  // A * I, computed after the gate opened
}

TEST(Runtime, ProfilerTimesEveryDispatch) {
  ContextOptions o;
  o.profiling = true;
  VulkanBackend be(o);
  ASSERT_TRUE(be.context().profiling()) << "lavapipe supports timestamps";
  std::vector<float> a = iota_floats(64 * 64);
  auto A = be.allocate(a.size() * 4), C = be.allocate(a.size() * 4);
  be.upload(A, a.data(), a.size() * 4);
  GemmDesc d{.M = 64, .N = 64, .K = 64};
  GemmDesc dt{.M = 63, .N = 64, .K = 64, .trans_a = true};  // packs A first: two kernels
  for (int i = 0; i < 5; ++i) be.gemm(d, A, A, C);
  be.gemm(dt, A, A, C);
  be.finish();
  const auto& events = be.context().profiler().events();
  ASSERT_EQ(events.size(), 7u);
  for (const auto& e : events) EXPECT_GT(e.duration_us, 0.0) << e.name;
  const auto table = be.context().profiler().table();
  ASSERT_EQ(table.size(), 2u);
  uint64_t calls = 0;
  for (const auto& row : table) calls += row.calls;
  EXPECT_EQ(calls, 7u);
  // The variant follows the device's texel-buffer limit (a device profile may rule texels out).
  const char* gemm_kernel = be.gemm_variant() == GemmVariant::Texel ? "linalg/gemm_texel" : "linalg/gemm_storage";
  EXPECT_NE(be.context().profiler().format_table().find(gemm_kernel), std::string::npos);

  const auto path = std::filesystem::temp_directory_path() / "trafficloc_test_trace.json";
  be.context().profiler().write_chrome_trace(path.string());
  std::ifstream f(path);
  const auto trace = nlohmann::json::parse(f);
  int dispatch_events = 0;
  for (const auto& ev : trace["traceEvents"])
    if (ev["ph"] == "X") {
      ++dispatch_events;
      EXPECT_GT(ev["dur"].get<double>(), 0.0);
    }
  EXPECT_EQ(dispatch_events, 7);
  std::filesystem::remove(path);
}

TEST(Runtime, TimesEachPipelinesFirstDispatchAlone) {
  ContextOptions o;
  o.time_first_dispatches = true;
  VulkanBackend be(o);
  std::vector<float> a = iota_floats(64 * 64);
  auto A = be.allocate(a.size() * 4), C = be.allocate(a.size() * 4);
  be.upload(A, a.data(), a.size() * 4);
  GemmDesc d{.M = 64, .N = 64, .K = 64};
  GemmDesc dt{.M = 63, .N = 64, .K = 64, .trans_a = true};  // packs A first: a second kernel
  for (int i = 0; i < 3; ++i) be.gemm(d, A, A, C);
  be.gemm(dt, A, A, C);
  be.finish();
  const auto& first = be.context().first_dispatches();
  ASSERT_EQ(first.size(), 2u) << "one entry per pipeline, at its first dispatch";
  EXPECT_NE(first[0].kernel.find("linalg/gemm_"), std::string::npos) << first[0].kernel;
  EXPECT_NE(first[1].kernel.find("linalg/gemm_pack"), std::string::npos) << first[1].kernel;
  for (const auto& f : first) EXPECT_GT(f.ms, 0.0) << f.kernel;
  VulkanBackend plain;
  plain.gemm(d, plain.allocate(a.size() * 4), plain.allocate(a.size() * 4), plain.allocate(a.size() * 4));
  plain.finish();
  EXPECT_TRUE(plain.context().first_dispatches().empty());
}

TEST(Runtime, ValidationMessengerCatchesAnInvalidCall) {
  ContextOptions o;
  o.validation = true;
  Context ctx(o);
  std::vector<std::string> seen;
  auto previous = set_validation_handler([&](const std::string& m) { seen.push_back(m); });
  const uint64_t before = validation_message_count();
  const bool provoked = provoke_validation_error_for_test(ctx);
  set_validation_handler(previous);
  ASSERT_TRUE(provoked);
  EXPECT_GT(validation_message_count(), before);
  ASSERT_FALSE(seen.empty());
  EXPECT_NE(seen[0].find("size"), std::string::npos) << seen[0];
}

TEST(Runtime, UnknownDeviceGivesAClearError) {
  ContextOptions o;
  o.device = "no-such-gpu";
  try {
    Context ctx(o);
    FAIL() << "expected an error";
  } catch (const VulkanError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-gpu"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("llvmpipe"), std::string::npos) << "lists the available devices";
  }
  o.device = "42";
  EXPECT_THROW(Context{o}, VulkanError);
}

TEST(Runtime, ChoosesDevicesByIndexNameAndType) {
  std::vector<DeviceInfo> devs(3);
  devs[0] = {.index = 0, .name = "llvmpipe (LLVM 15)", .type = DeviceType::Cpu};
  devs[1] = {.index = 1, .name = "Mali-G610", .type = DeviceType::IntegratedGpu};
  devs[2] = {.index = 2, .name = "NVIDIA RTX", .type = DeviceType::DiscreteGpu};
  unsetenv("TRAFFICLOC_DEVICE");
  EXPECT_EQ(choose_device(devs, ""), 2u);
  EXPECT_EQ(choose_device(devs, "mali"), 1u);
  EXPECT_EQ(choose_device(devs, "0"), 0u);
  devs.pop_back();
  EXPECT_EQ(choose_device(devs, ""), 1u);  // integrated before CPU
  EXPECT_THROW(choose_device({}, ""), VulkanError);
}

TEST(Runtime, SavesThePipelineCache) {
  const auto dir = std::filesystem::temp_directory_path() / "trafficloc_test_pipeline_cache";
  std::filesystem::remove_all(dir);
  std::string file;
  {
    ContextOptions o;
    o.pipeline_cache_dir = dir.string();
    VulkanBackend be(o);
    std::vector<float> a(16, 1.f);
    auto A = be.allocate(64), C = be.allocate(64);
    be.upload(A, a.data(), 64);
    be.gemm(GemmDesc{.M = 4, .N = 4, .K = 4}, A, A, C);
    be.finish();
  }
  bool found = false;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    found = found || e.path().filename().string().rfind("pipelines-", 0) == 0;
  EXPECT_TRUE(found);
  std::filesystem::remove_all(dir);
}

TEST(Runtime, RejectsForeignBuffersAndBadDispatches) {
  VulkanBackend a, b;
  auto x = a.allocate(64);
  auto y = b.allocate(64);
  GemmDesc d{.M = 4, .N = 4, .K = 4};
  EXPECT_NO_THROW(b.gemm(d, y, y, y));
  EXPECT_THROW(b.gemm(d, x, x, x), Error);  // x lives on the other context
  std::vector<Binding> bindings = {in(BufferSlice(x)), out(BufferSlice(x))};
  EXPECT_THROW(a.context().dispatch({"no/such_kernel"}, bindings, nullptr, 0, 1), VulkanError);
  char big[200] = {};
  EXPECT_THROW(a.context().dispatch({"linalg/gemm_pack"}, bindings, big, sizeof big, 1), Error);
  a.finish();
  b.finish();
}

}  // namespace
}  // namespace trafficloc::vk

namespace trafficloc::vk {
namespace {

TEST(ShaderRegistry, EmbedsEveryKernelAsSpirv) {
  const auto shaders = all_shaders();
  ASSERT_GE(shaders.size(), 3u);
  std::set<std::string_view> names;
  for (const auto& s : shaders) {
    EXPECT_TRUE(names.insert(s.name).second) << "duplicate kernel name " << s.name;
    ASSERT_GE(s.size_bytes, 20u) << s.name;
    EXPECT_EQ(s.size_bytes % 4, 0u) << s.name;
    uint32_t magic;
    std::memcpy(&magic, s.code, 4);
    EXPECT_EQ(magic, 0x07230203u) << s.name << " is not SPIR-V";
  }
  EXPECT_NE(find_shader("linalg/gemm_texel"), nullptr);
  EXPECT_NE(find_shader("linalg/gemm_storage"), nullptr);
  EXPECT_EQ(find_shader("linalg/no_such_kernel"), nullptr);
}

}  // namespace
}  // namespace trafficloc::vk
