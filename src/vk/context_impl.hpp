#pragma once
// Internals of vk::Context: device, queue, allocators, pipelines, and the batch (command
// buffer) being recorded plus those in flight.
#include <deque>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "trafficloc/vk/context.hpp"
#include "vk/instance.hpp"
#include "vk/memory.hpp"
#include "vk/pipeline_cache.hpp"

namespace trafficloc::vk {

// One command buffer with everything it needs until its fence signals.
struct Batch {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  std::vector<VkDescriptorPool> pools;
  size_t pool_index = 0;
  VkQueryPool queries = VK_NULL_HANDLE;
  uint32_t queries_used = 0;
  std::vector<std::string> query_names;  // one per (begin, end) pair
  std::vector<BufferPtr> refs;           // buffers used: kept alive and marked pending
  Ticket ticket = 0;
  bool recording = false;
  bool empty = true;
};

struct Range {
  VkBuffer buffer;
  std::size_t begin, end;
};

struct Context::Impl {
  explicit Impl(const ContextOptions& options);
  ~Impl();

  ContextOptions options;
  std::unique_ptr<Instance> instance;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  DeviceInfo info;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queue_family = 0;
  VkCommandPool command_pool = VK_NULL_HANDLE;
  std::unique_ptr<BlockAllocator> device_memory;   // buffers
  std::unique_ptr<BlockAllocator> staging_memory;  // host-visible, when buffers are not
  std::unique_ptr<PipelineCache> pipelines;
  Profiler profiler;
  bool profiling = false;
  uint32_t query_capacity = 2048;
  uint64_t first_timestamp = 0;
  bool have_first_timestamp = false;

  std::unique_ptr<Batch> current;
  std::deque<std::unique_ptr<Batch>> in_flight;
  std::vector<std::unique_ptr<Batch>> free_batches;
  Ticket next_ticket = 1;
  Ticket completed_ticket = 0;

  // Hazard tracking since the last barrier in the current batch.
  std::vector<Range> written, read;

  uint64_t dispatches = 0, submits = 0, barriers = 0, host_fallbacks = 0;
  // ContextOptions::time_first_dispatches: the host time of each pipeline's first dispatch.
  std::vector<FirstDispatch> first_dispatches;
  std::set<const Pipeline*> dispatched;

  Batch& batch();  // the batch being recorded (begun on demand)
  std::unique_ptr<Batch> make_batch();
  void begin(Batch& b);
  void recycle(Batch& b);
  void reference(Batch& b, Buffer& buf);
  // Inserts a barrier when [ranges] conflict with earlier recorded work.
  void order(const std::vector<std::pair<Range, bool /*writes*/>>& accesses);
  void full_barrier(VkCommandBuffer cmd);
  VkDescriptorSet allocate_set(Batch& b, VkDescriptorSetLayout layout);
  DeviceBuffer& device_buffer(const BufferSlice& s, const char* what) const;
  void wait_until(Ticket t);
  void collect_timestamps(Batch& b);
  void finish_pending_uses(Buffer& buf);
  // A host-visible buffer for one staged upload or download (discrete-GPU memory path).
  std::shared_ptr<DeviceBuffer> staging_buffer(std::size_t bytes, Backend& owner);
  Ticket flush();
};

}  // namespace trafficloc::vk
