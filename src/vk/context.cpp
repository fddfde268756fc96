#include "trafficloc/vk/context.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>

#include "trafficloc/vk/validation.hpp"
#include "vk/context_impl.hpp"
#include "vk/device_query.hpp"

namespace trafficloc::vk {

namespace {

bool env_flag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

bool overlaps(const Range& a, const Range& b) {
  return a.buffer == b.buffer && a.begin < b.end && b.begin < a.end;
}

std::string profile_note(const DeviceInfo& d) {
  return d.profile.empty() ? std::string() : " (device profile " + d.profile + ")";
}

// A pipeline layout with more descriptors of a kind than the stage may use is invalid usage;
// kernels that need more have a fallback (VulkanKernels), so reaching this is a bug.
void check_descriptor_counts(const DeviceInfo& d, const std::string& kernel, std::span<const Binding> bindings) {
  uint32_t storage = 0, texel = 0;
  for (const Binding& b : bindings) (b.as == BindAs::StorageBuffer ? storage : texel)++;
  if (storage > d.max_storage_buffers_per_stage || texel > d.max_sampled_per_stage ||
      storage + texel > d.max_resources_per_stage)
    throw VulkanError("vulkan dispatch " + kernel + ": " + std::to_string(storage) + " storage buffers and " +
                      std::to_string(texel) + " texel buffers exceed what one shader stage may bind (" +
                      std::to_string(d.max_storage_buffers_per_stage) + " and " +
                      std::to_string(d.max_sampled_per_stage) + ")" + profile_note(d));
}

}  // namespace

uint32_t float_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

// ---------------------------------------------------------------------------------------------
// Set-up and tear-down

Context::Impl::Impl(const ContextOptions& opts) : options(opts) {
  options.validation = options.validation || validation_requested_by_env();
  options.profiling = options.profiling || env_flag("TRAFFICLOC_PROFILE");
  options.force_staging = options.force_staging || env_flag("TRAFFICLOC_VK_FORCE_STAGING");
  options.time_first_dispatches = options.time_first_dispatches || env_flag("TRAFFICLOC_TIME_FIRST_DISPATCH");
  instance = std::make_unique<Instance>(options.validation);

  auto pds = instance->physical_devices();
  std::vector<DeviceInfo> infos;
  for (uint32_t i = 0; i < pds.size(); ++i) infos.push_back(query_device(pds[i], i));
  const uint32_t chosen = choose_device(infos, options.device);
  physical = pds[chosen];
  info = infos[chosen];
  if (options.profile) {
    info = apply_profile(info, *options.profile);
  } else {
    const std::string profile = options.device_profile.empty() ? device_profile_from_env() : options.device_profile;
    if (!profile.empty() && profile != "none") info = apply_profile(info, find_device_profile(profile));
  }
  if (info.api_version < VK_API_VERSION_1_2)
    throw VulkanError("device '" + info.name + "' supports only Vulkan " + info.api_version_string() +
                      "; trafficloc needs 1.2");
  queue_family = find_compute_queue_family(physical);
  if (queue_family == UINT32_MAX) throw VulkanError("device '" + info.name + "' has no compute queue");

  const float priority = 1.f;
  VkDeviceQueueCreateInfo qi{};
  qi.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  qi.queueFamilyIndex = queue_family;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  // 16-bit storage buffers (fp16 tensors) where the device, under its profile, offers them; a
  // profile that turns them off leaves the feature disabled, so the validation layer would
  // report any fp16 shader dispatched anyway.
  VkPhysicalDeviceVulkan11Features f11{};
  f11.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES;
  f11.storageBuffer16BitAccess = info.storage_buffer_16bit ? VK_TRUE : VK_FALSE;
  VkDeviceCreateInfo di{};
  di.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  di.pNext = &f11;
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  TL_VK(api().vkCreateDevice(physical, &di, nullptr, &device), "vkCreateDevice");
  api().vkGetDeviceQueue(device, queue_family, 0, &queue);

  VkCommandPoolCreateInfo cp{};
  cp.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  cp.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  cp.queueFamilyIndex = queue_family;
  TL_VK(api().vkCreateCommandPool(device, &cp, nullptr, &command_pool), "vkCreateCommandPool");

  const std::size_t align = std::max<std::size_t>(
      {info.min_storage_buffer_offset_alignment, info.min_texel_buffer_offset_alignment, 16});
  const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  if (info.unified_memory && !options.force_staging) {
    device_memory = std::make_unique<BlockAllocator>(device, physical, host | VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                                                     host | VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                                                     options.block_bytes, align, "buffers");
  } else {
    // Device-local buffers; on lavapipe with force_staging the same memory type is used but
    // treated as device-only, which exercises the staging path.
    device_memory = std::make_unique<BlockAllocator>(device, physical, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                                                     VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, options.block_bytes,
                                                     align, "buffers");
    staging_memory = std::make_unique<BlockAllocator>(device, physical, host, host | VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
                                                      std::size_t(16) << 20, align, "staging");
  }
  pipelines = std::make_unique<PipelineCache>(device, info, options.pipeline_cache_dir);
  profiling = options.profiling && info.timestamps;
}

Context::Impl::~Impl() {
  if (device) {
    api().vkDeviceWaitIdle(device);
    auto destroy = [&](Batch& b) {
      for (auto& buf : b.refs) static_cast<DeviceBuffer&>(*buf).pending_uses--;
      b.refs.clear();
      for (auto p : b.pools) api().vkDestroyDescriptorPool(device, p, nullptr);
      if (b.queries) api().vkDestroyQueryPool(device, b.queries, nullptr);
      api().vkDestroyFence(device, b.fence, nullptr);
    };
    if (current) destroy(*current);
    for (auto& b : in_flight) destroy(*b);
    for (auto& b : free_batches) destroy(*b);
    current.reset();
    in_flight.clear();
    free_batches.clear();
    pipelines.reset();
    staging_memory.reset();
    device_memory.reset();
    api().vkDestroyCommandPool(device, command_pool, nullptr);
    api().vkDestroyDevice(device, nullptr);
  }
}

Context::Context(const ContextOptions& options) : impl_(std::make_unique<Impl>(options)) {}

Context::~Context() = default;

const DeviceInfo& Context::device() const { return impl_->info; }
uint32_t Context::local_size(uint32_t preferred) const {
  const DeviceInfo& d = impl_->info;
  return std::max(1u, std::min({preferred, d.max_workgroup_invocations, d.max_workgroup_size[0]}));
}
const ContextOptions& Context::options() const { return impl_->options; }
Profiler& Context::profiler() { return impl_->profiler; }
bool Context::profiling() const { return impl_->profiling; }
bool Context::unified_memory() const { return impl_->staging_memory == nullptr; }
uint64_t Context::dispatch_count() const { return impl_->dispatches; }
uint64_t Context::submit_count() const { return impl_->submits; }
uint64_t Context::barrier_count() const { return impl_->barriers; }
void Context::count_host_fallback() { impl_->host_fallbacks++; }
uint64_t Context::host_fallback_count() const { return impl_->host_fallbacks; }
const std::vector<FirstDispatch>& Context::first_dispatches() const { return impl_->first_dispatches; }
std::size_t Context::memory_reserved_bytes() const { return impl_->device_memory->reserved_bytes(); }
std::size_t Context::memory_in_use_bytes() const { return impl_->device_memory->used_bytes(); }

// ---------------------------------------------------------------------------------------------
// Batches

std::unique_ptr<Batch> Context::Impl::make_batch() {
  auto b = std::make_unique<Batch>();
  VkCommandBufferAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  ai.commandPool = command_pool;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  TL_VK(api().vkAllocateCommandBuffers(device, &ai, &b->cmd), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fi{};
  fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  TL_VK(api().vkCreateFence(device, &fi, nullptr, &b->fence), "vkCreateFence");
  if (profiling) {
    VkQueryPoolCreateInfo qi{};
    qi.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = query_capacity;
    TL_VK(api().vkCreateQueryPool(device, &qi, nullptr, &b->queries), "vkCreateQueryPool");
  }
  return b;
}

void Context::Impl::begin(Batch& b) {
  VkCommandBufferBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  TL_VK(api().vkBeginCommandBuffer(b.cmd, &bi), "vkBeginCommandBuffer");
  if (b.queries) api().vkCmdResetQueryPool(b.cmd, b.queries, 0, query_capacity);
  b.recording = true;
  b.empty = true;
  // Work of earlier submissions must be visible to this one: one barrier at the start covers
  // every hazard across submit boundaries (a barrier's first scope includes earlier submits).
  if (submits > 0) full_barrier(b.cmd);
  written.clear();
  read.clear();
}

Batch& Context::Impl::batch() {
  if (!current) {
    if (!free_batches.empty()) {
      current = std::move(free_batches.back());
      free_batches.pop_back();
    } else {
      current = make_batch();
    }
  }
  if (!current->recording) begin(*current);
  return *current;
}

void Context::Impl::recycle(Batch& b) {
  collect_timestamps(b);
  for (auto& buf : b.refs) static_cast<DeviceBuffer&>(*buf).pending_uses--;
  b.refs.clear();
  for (auto p : b.pools) api().vkResetDescriptorPool(device, p, 0);
  b.pool_index = 0;
  b.queries_used = 0;
  b.query_names.clear();
  TL_VK(api().vkResetFences(device, 1, &b.fence), "vkResetFences");
  TL_VK(api().vkResetCommandBuffer(b.cmd, 0), "vkResetCommandBuffer");
}

void Context::Impl::reference(Batch& b, Buffer& buf) {
  auto& db = static_cast<DeviceBuffer&>(buf);
  // One reference per batch is enough; the linear scan is over a short recent window.
  for (auto it = b.refs.rbegin(); it != b.refs.rend() && it - b.refs.rbegin() < 16; ++it)
    if (it->get() == &buf) return;
  db.pending_uses++;
  b.refs.push_back(buf.shared_from_this());
}

void Context::Impl::full_barrier(VkCommandBuffer cmd) {
  VkMemoryBarrier mb{};
  mb.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_HOST_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT;
  api().vkCmdPipelineBarrier(cmd,
                             VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                                 VK_PIPELINE_STAGE_HOST_BIT,
                             VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &mb,
                             0, nullptr, 0, nullptr);
  ++barriers;
}

void Context::Impl::order(const std::vector<std::pair<Range, bool>>& accesses) {
  bool hazard = false;
  for (const auto& [r, writes] : accesses) {
    for (const auto& w : written) hazard = hazard || overlaps(r, w);          // RAW, WAW
    if (writes)
      for (const auto& x : read) hazard = hazard || overlaps(r, x);           // WAR
    if (hazard) break;
  }
  if (hazard) {
    full_barrier(current->cmd);
    written.clear();
    read.clear();
  }
  for (const auto& [r, writes] : accesses) (writes ? written : read).push_back(r);
}

VkDescriptorSet Context::Impl::allocate_set(Batch& b, VkDescriptorSetLayout layout) {
  for (;;) {
    if (b.pool_index == b.pools.size()) {
      VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2048},
                                      {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1024}};
      VkDescriptorPoolCreateInfo pi{};
      pi.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
      pi.maxSets = 512;
      pi.poolSizeCount = 2;
      pi.pPoolSizes = sizes;
      VkDescriptorPool pool;
      TL_VK(api().vkCreateDescriptorPool(device, &pi, nullptr, &pool), "vkCreateDescriptorPool");
      b.pools.push_back(pool);
    }
    VkDescriptorSetAllocateInfo ai{};
    ai.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    ai.descriptorPool = b.pools[b.pool_index];
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &layout;
    VkDescriptorSet set;
    VkResult r = api().vkAllocateDescriptorSets(device, &ai, &set);
    if (r == VK_SUCCESS) return set;
    if (r != VK_ERROR_OUT_OF_POOL_MEMORY && r != VK_ERROR_FRAGMENTED_POOL) check(r, "vkAllocateDescriptorSets");
    ++b.pool_index;  // this pool is full: move on to the next (created on demand)
  }
}

DeviceBuffer& Context::Impl::device_buffer(const BufferSlice& s, const char* what) const {
  TL_CHECK(s.buffer, "vulkan: " << what << " is an empty buffer slice");
  auto* db = dynamic_cast<DeviceBuffer*>(s.buffer);
  TL_CHECK(db && (&db->allocator() == device_memory.get() || &db->allocator() == staging_memory.get()),
           "vulkan: " << what << " is not a buffer of this Vulkan context");
  TL_CHECK(s.offset <= db->size_bytes(), "vulkan: " << what << " offset " << s.offset << " is past the end ("
                                                    << db->size_bytes() << " bytes)");
  return *db;
}

// ---------------------------------------------------------------------------------------------
// Submission and completion

Ticket Context::Impl::flush() {
  if (!current || !current->recording) return completed_ticket >= next_ticket - 1 ? 0 : next_ticket - 1;
  Batch& b = *current;
  // Make device writes visible to the host once the fence has signalled.
  VkMemoryBarrier mb{};
  mb.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  api().vkCmdPipelineBarrier(b.cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                             VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  TL_VK(api().vkEndCommandBuffer(b.cmd), "vkEndCommandBuffer");
  b.recording = false;
  VkSubmitInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &b.cmd;
  TL_VK(api().vkQueueSubmit(queue, 1, &si, b.fence), "vkQueueSubmit");
  ++submits;
  b.ticket = next_ticket++;
  in_flight.push_back(std::move(current));
  written.clear();
  read.clear();
  return in_flight.back()->ticket;
}

void Context::Impl::wait_until(Ticket t) {
  while (!in_flight.empty() && in_flight.front()->ticket <= t) {
    Batch& b = *in_flight.front();
    TL_VK(api().vkWaitForFences(device, 1, &b.fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    completed_ticket = b.ticket;
    recycle(b);
    free_batches.push_back(std::move(in_flight.front()));
    in_flight.pop_front();
  }
}

void Context::Impl::collect_timestamps(Batch& b) {
  if (!b.queries || b.queries_used == 0) return;
  std::vector<uint64_t> ts(b.queries_used);
  TL_VK(api().vkGetQueryPoolResults(device, b.queries, 0, b.queries_used, ts.size() * 8, ts.data(), 8,
                                    VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
        "vkGetQueryPoolResults");
  if (!have_first_timestamp) {
    first_timestamp = ts[0];
    have_first_timestamp = true;
  }
  const double ns = info.timestamp_period_ns;
  for (uint32_t i = 0; i + 1 < b.queries_used; i += 2) {
    ProfileEvent e;
    e.name = b.query_names[i / 2];
    e.start_us = double(ts[i] - std::min(ts[i], first_timestamp)) * ns * 1e-3;
    e.duration_us = double(ts[i + 1] - std::min(ts[i + 1], ts[i])) * ns * 1e-3;
    e.submit = b.ticket;
    profiler.add(std::move(e));
  }
}

std::shared_ptr<DeviceBuffer> Context::Impl::staging_buffer(std::size_t bytes, Backend& owner) {
  return std::make_shared<DeviceBuffer>(*staging_memory, staging_memory->allocate(bytes), bytes, owner, device);
}

void Context::Impl::finish_pending_uses(Buffer& buf) {
  if (static_cast<DeviceBuffer&>(buf).pending_uses > 0) {
    flush();
    wait_until(next_ticket - 1);
  }
}

Ticket Context::flush() { return impl_->flush(); }
void Context::wait(Ticket t) { impl_->wait_until(t); }
bool Context::done(Ticket t) {
  auto& I = *impl_;
  while (!I.in_flight.empty() && I.in_flight.front()->ticket <= t) {
    if (api().vkGetFenceStatus(I.device, I.in_flight.front()->fence) != VK_SUCCESS) return false;
    I.wait_until(I.in_flight.front()->ticket);
  }
  return true;
}
void Context::finish() {
  impl_->flush();
  impl_->wait_until(impl_->next_ticket - 1);
}

// ---------------------------------------------------------------------------------------------
// Memory

BufferPtr Context::allocate(std::size_t bytes, Backend& owner) {
  const DeviceInfo& d = impl_->info;
  if (bytes > d.max_memory_allocation_size)
    throw VulkanError("a buffer of " + std::to_string(bytes >> 20) + " MiB exceeds the largest allocation of " +
                      d.name + (d.profile.empty() ? "" : " under profile " + d.profile) + " (" +
                      std::to_string(d.max_memory_allocation_size >> 20) + " MiB)");
  auto range = impl_->device_memory->allocate(bytes);
  return std::make_shared<DeviceBuffer>(*impl_->device_memory, range, bytes, owner, impl_->device);
}

void Context::upload(const BufferSlice& dst, const void* src, std::size_t bytes) {
  auto& I = *impl_;
  DeviceBuffer& db = I.device_buffer(dst, "upload destination");
  TL_CHECK(dst.offset + bytes <= db.size_bytes(), "vulkan upload: " << bytes << " bytes at offset " << dst.offset
                                                                    << " overflow a " << db.size_bytes() << "-byte buffer");
  if (bytes == 0) return;
  if (!I.staging_memory) {
    I.finish_pending_uses(db);  // queued work may still read the old contents
    std::memcpy(static_cast<unsigned char*>(db.host_data()) + dst.offset, src, bytes);
    return;
  }
  // Staging: copy into a host-visible buffer now, record the device copy in stream order.
  auto staging = I.staging_buffer(bytes, db.backend());
  std::memcpy(staging->host_data(), src, bytes);
  copy(BufferSlice(*staging), dst, bytes);
}

void Context::download(const BufferSlice& src, void* dst, std::size_t bytes) {
  auto& I = *impl_;
  DeviceBuffer& db = I.device_buffer(src, "download source");
  TL_CHECK(src.offset + bytes <= db.size_bytes(), "vulkan download: " << bytes << " bytes at offset " << src.offset
                                                                      << " overflow a " << db.size_bytes() << "-byte buffer");
  if (bytes == 0) return;
  if (!I.staging_memory) {
    I.finish_pending_uses(db);
    std::memcpy(dst, static_cast<const unsigned char*>(db.host_data()) + src.offset, bytes);
    return;
  }
  auto staging = I.staging_buffer(bytes, db.backend());
  copy(src, BufferSlice(*staging), bytes);
  finish();
  std::memcpy(dst, staging->host_data(), bytes);
}

// ---------------------------------------------------------------------------------------------
// Recording

void Context::prepare(const Kernel& kernel, std::span<const BindAs> layout) { impl_->pipelines->get(kernel, layout); }

void Context::dispatch(const Kernel& kernel, std::span<const Binding> bindings, const void* push,
                       std::size_t push_bytes, uint32_t gx, uint32_t gy, uint32_t gz) {
  auto& I = *impl_;
  TL_CHECK(push_bytes <= I.info.max_push_constants_bytes,
           "vulkan dispatch " << kernel.name << ": push constants of " << push_bytes << " bytes exceed the "
                              << I.info.max_push_constants_bytes << " of the device" << profile_note(I.info));
  TL_CHECK(
      kernel.local_size_x <= I.info.max_workgroup_invocations && kernel.local_size_x <= I.info.max_workgroup_size[0],
      "vulkan dispatch " << kernel.name << ": workgroup size " << kernel.local_size_x << " exceeds the device limit "
                         << I.info.max_workgroup_invocations << profile_note(I.info));
  check_descriptor_counts(I.info, kernel.name, bindings);
  TL_CHECK(gx <= I.info.max_workgroup_count[0] && gy <= I.info.max_workgroup_count[1] &&
               gz <= I.info.max_workgroup_count[2],
           "vulkan dispatch " << kernel.name << ": " << gx << "x" << gy << "x" << gz
                              << " workgroups exceed the device limit");
  std::vector<BindAs> layout(bindings.size());
  for (size_t i = 0; i < bindings.size(); ++i) layout[i] = bindings[i].as;
  const Pipeline& p = I.pipelines->get(kernel, layout);
  if (gx == 0 || gy == 0 || gz == 0) return;  // nothing to do
  // The first dispatch of a pipeline alone, timed on the host (everything before it finished).
  const bool time_this = I.options.time_first_dispatches && I.dispatched.insert(&p).second;
  if (time_this) finish();
  const auto t_first = time_this ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};

  // When timestamps would overflow this batch's query pool, submit it and continue in a new one.
  if (I.profiling && I.current && I.current->recording && I.current->queries_used + 2 > I.query_capacity) I.flush();
  Batch& b = I.batch();

  std::vector<VkDescriptorBufferInfo> buffer_infos(bindings.size());
  std::vector<VkBufferView> views(bindings.size());
  std::vector<VkWriteDescriptorSet> writes(bindings.size());
  std::vector<std::pair<Range, bool>> accesses;
  VkDescriptorSet set = I.allocate_set(b, p.set_layout);
  for (size_t i = 0; i < bindings.size(); ++i) {
    const Binding& bd = bindings[i];
    DeviceBuffer& db = I.device_buffer(bd.slice, ("binding " + std::to_string(i) + " of " + kernel.name).c_str());
    std::size_t range = bd.range ? bd.range : db.size_bytes() - bd.slice.offset;
    TL_CHECK(bd.slice.offset + range <= db.size_bytes(),
             "vulkan dispatch " << kernel.name << ": binding " << i << " range overflows its buffer");
    TL_CHECK(range > 0, "vulkan dispatch " << kernel.name << ": binding " << i << " is empty");
    I.reference(b, db);
    writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    writes[i].dstSet = set;
    writes[i].dstBinding = static_cast<uint32_t>(i);
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = descriptor_type(bd.as);
    if (bd.as == BindAs::StorageBuffer) {
      TL_CHECK(bd.slice.offset % std::max<uint64_t>(1, I.info.min_storage_buffer_offset_alignment) == 0,
               "vulkan dispatch " << kernel.name << ": binding " << i << " offset " << bd.slice.offset
                                  << " is not aligned to " << I.info.min_storage_buffer_offset_alignment);
      // An explicit range is what the kernel reads: refuse it rather than bind less. A binding
      // "to the end of the buffer" only needs to reach the data, which starts at its offset.
      if (bd.range && range > I.info.max_storage_buffer_range)
        throw VulkanError("vulkan dispatch " + kernel.name + ": binding " + std::to_string(i) + " spans " +
                          std::to_string(range >> 20) + " MiB, above the storage-buffer range of " +
                          std::to_string(I.info.max_storage_buffer_range >> 20) + " MiB" + profile_note(I.info) +
                          "; use a smaller input or a device with a larger range");
      range = std::min<std::size_t>(range, I.info.max_storage_buffer_range);
      buffer_infos[i] = {db.vk_buffer(), db.block_offset() + bd.slice.offset, range};
      writes[i].pBufferInfo = &buffer_infos[i];
    } else {
      const std::size_t texel = bd.as == BindAs::UniformTexelRGBA32F   ? 16
                                : bd.as == BindAs::UniformTexelRGBA16F ? 8
                                                                       : 4;
      TL_CHECK(bd.slice.offset % std::max<uint64_t>(1, I.info.min_texel_buffer_offset_alignment) == 0,
               "vulkan dispatch " << kernel.name << ": texel binding " << i << " offset is not aligned");
      if (bd.range && range / texel > I.info.max_texel_buffer_elements)
        throw VulkanError("vulkan dispatch " + kernel.name + ": texel binding " + std::to_string(i) + " spans " +
                          std::to_string(range / texel) + " texels, above the device's " +
                          std::to_string(I.info.max_texel_buffer_elements) + profile_note(I.info));
      range = std::min<std::size_t>(range / texel, I.info.max_texel_buffer_elements) * texel;
      TL_CHECK(range > 0, "vulkan dispatch " << kernel.name << ": texel binding " << i << " is smaller than a texel");
      const VkFormat format = bd.as == BindAs::UniformTexelRGBA32F   ? VK_FORMAT_R32G32B32A32_SFLOAT
                              : bd.as == BindAs::UniformTexelRGBA16F ? VK_FORMAT_R16G16B16A16_SFLOAT
                                                                     : VK_FORMAT_R32_SFLOAT;
      views[i] = db.view(format, bd.slice.offset, range);
      writes[i].pTexelBufferView = &views[i];
    }
    const std::size_t begin = db.block_offset() + bd.slice.offset;
    accesses.push_back({Range{db.vk_buffer(), begin, begin + range}, bd.access != Access::Read});
  }
  api().vkUpdateDescriptorSets(I.device, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
  I.order(accesses);

  api().vkCmdBindPipeline(b.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
  api().vkCmdBindDescriptorSets(b.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, 1, &set, 0, nullptr);
  if (push_bytes) api().vkCmdPushConstants(b.cmd, p.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0,
                                           static_cast<uint32_t>((push_bytes + 3) / 4 * 4), push);
  const bool timed = I.profiling && b.queries;
  if (timed) api().vkCmdWriteTimestamp(b.cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, b.queries, b.queries_used++);
  api().vkCmdDispatch(b.cmd, gx, gy, gz);
  if (timed) {
    api().vkCmdWriteTimestamp(b.cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, b.queries, b.queries_used++);
    b.query_names.push_back(p.label);
  }
  b.empty = false;
  ++I.dispatches;
  if (time_this) {
    finish();
    I.first_dispatches.push_back(
        {p.label, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_first).count()});
  }
}

void Context::fill(const BufferSlice& dst, std::size_t bytes, uint32_t value) {
  auto& I = *impl_;
  DeviceBuffer& db = I.device_buffer(dst, "fill destination");
  TL_CHECK(bytes % 4 == 0 && dst.offset % 4 == 0, "vulkan fill: offset and size must be multiples of 4");
  TL_CHECK(dst.offset + bytes <= db.size_bytes(), "vulkan fill: range overflows its buffer");
  if (bytes == 0) return;
  Batch& b = I.batch();
  I.reference(b, db);
  const std::size_t begin = db.block_offset() + dst.offset;
  I.order({{Range{db.vk_buffer(), begin, begin + bytes}, true}});
  api().vkCmdFillBuffer(b.cmd, db.vk_buffer(), begin, bytes, value);
  b.empty = false;
}

void Context::copy(const BufferSlice& src, const BufferSlice& dst, std::size_t bytes) {
  copy_rows(src, bytes, dst, bytes, 1, bytes);
}

void Context::copy_rows(const BufferSlice& src, std::size_t src_pitch, const BufferSlice& dst, std::size_t dst_pitch,
                        std::size_t rows, std::size_t row_bytes) {
  auto& I = *impl_;
  DeviceBuffer& s = I.device_buffer(src, "copy source");
  DeviceBuffer& d = I.device_buffer(dst, "copy destination");
  auto span = [&](std::size_t pitch) { return rows == 0 ? 0 : (rows - 1) * pitch + row_bytes; };
  const std::size_t src_span = span(src_pitch), dst_span = span(dst_pitch);
  TL_CHECK(src.offset + src_span <= s.size_bytes() && dst.offset + dst_span <= d.size_bytes(),
           "vulkan copy: range overflows its buffer");
  if (rows == 0 || row_bytes == 0) return;
  Batch& b = I.batch();
  I.reference(b, s);
  I.reference(b, d);
  const std::size_t sb = s.block_offset() + src.offset, dbeg = d.block_offset() + dst.offset;
  I.order({{Range{s.vk_buffer(), sb, sb + src_span}, false}, {Range{d.vk_buffer(), dbeg, dbeg + dst_span}, true}});
  std::vector<VkBufferCopy> regions(rows);
  for (std::size_t r = 0; r < rows; ++r) regions[r] = {sb + r * src_pitch, dbeg + r * dst_pitch, row_bytes};
  api().vkCmdCopyBuffer(b.cmd, s.vk_buffer(), d.vk_buffer(), uint32_t(rows), regions.data());
  b.empty = false;
}

bool provoke_validation_error_for_test(Context& ctx) {
  if (!ctx.options().validation) return false;
  // A buffer with size 0 is invalid usage (VUID-VkBufferCreateInfo-size-00912).
  VkBufferCreateInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bi.size = 0;
  bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer buf = VK_NULL_HANDLE;
  if (api().vkCreateBuffer(ctx.impl().device, &bi, nullptr, &buf) == VK_SUCCESS && buf)
    api().vkDestroyBuffer(ctx.impl().device, buf, nullptr);
  return true;
}

}  // namespace trafficloc::vk
