#include "vk/memory.hpp"

#include <algorithm>

#include <string>
#include <tuple>

#include "trafficloc/vk/error.hpp"

namespace trafficloc::vk {

namespace {
std::size_t align_up(std::size_t x, std::size_t a) { return (x + a - 1) / a * a; }

constexpr VkBufferUsageFlags kUsage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
    VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
    VK_BUFFER_USAGE_TRANSFER_DST_BIT;
}  // namespace

BlockAllocator::BlockAllocator(VkDevice device, VkPhysicalDevice pd, VkMemoryPropertyFlags required,
                               VkMemoryPropertyFlags preferred, std::size_t block_bytes,
                               std::size_t alignment, const char* what)
    : device_(device), block_bytes_(block_bytes), alignment_(alignment), what_(what) {
  VkPhysicalDeviceMemoryProperties mem{};
  api().vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  // Which memory types a buffer with our usage may live in.
  VkBufferCreateInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bi.size = 4096;
  bi.usage = kUsage;
  VkBuffer probe;
  TL_VK(api().vkCreateBuffer(device_, &bi, nullptr, &probe), "vkCreateBuffer");
  VkMemoryRequirements req;
  api().vkGetBufferMemoryRequirements(device_, probe, &req);
  api().vkDestroyBuffer(device_, probe, nullptr);

  int best = -1;
  for (uint32_t i = 0; i < mem.memoryTypeCount; ++i) {
    const auto flags = mem.memoryTypes[i].propertyFlags;
    if (!(req.memoryTypeBits & (1u << i)) || (flags & required) != required) continue;
    if (best < 0 || ((flags & preferred) == preferred &&
                     (mem.memoryTypes[best].propertyFlags & preferred) != preferred))
      best = static_cast<int>(i);
  }
  if (best < 0) throw VulkanError(std::string("no suitable memory type for ") + what_);
  memory_type_ = static_cast<uint32_t>(best);
  host_visible_ = mem.memoryTypes[best].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
  alignment_ = std::max<std::size_t>({alignment_, std::size_t(req.alignment), std::size_t(64)});
}

BlockAllocator::~BlockAllocator() {
  for (auto& b : blocks_) {
    if (b->mapped) api().vkUnmapMemory(device_, b->memory);
    api().vkDestroyBuffer(device_, b->buffer, nullptr);
    api().vkFreeMemory(device_, b->memory, nullptr);
  }
}

MemoryBlock* BlockAllocator::new_block(std::size_t bytes) {
  auto b = std::make_unique<MemoryBlock>();
  b->size = bytes;
  VkBufferCreateInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bi.size = bytes;
  bi.usage = kUsage;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  TL_VK(api().vkCreateBuffer(device_, &bi, nullptr, &b->buffer), "vkCreateBuffer");
  VkMemoryRequirements req;
  api().vkGetBufferMemoryRequirements(device_, b->buffer, &req);
  VkMemoryAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = memory_type_;
  VkResult r = api().vkAllocateMemory(device_, &ai, nullptr, &b->memory);
  if (r != VK_SUCCESS) {
    api().vkDestroyBuffer(device_, b->buffer, nullptr);
    check(r, (std::string("vkAllocateMemory (") + std::to_string(bytes >> 20) + " MiB for " + what_ + ")").c_str());
  }
  TL_VK(api().vkBindBufferMemory(device_, b->buffer, b->memory, 0), "vkBindBufferMemory");
  if (host_visible_) {
    void* p = nullptr;
    TL_VK(api().vkMapMemory(device_, b->memory, 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory");
    b->mapped = static_cast<unsigned char*>(p);
  }
  b->free_ranges[0] = bytes;
  blocks_.push_back(std::move(b));
  return blocks_.back().get();
}

BlockAllocator::Range BlockAllocator::allocate(std::size_t bytes) {
  const std::size_t size = align_up(std::max<std::size_t>(bytes, 1), alignment_);
  // First fit over existing blocks.
  for (auto& b : blocks_) {
    for (auto it = b->free_ranges.begin(); it != b->free_ranges.end(); ++it) {
      if (it->second < size) continue;
      const std::size_t off = it->first, left = it->second - size;
      b->free_ranges.erase(it);
      if (left) b->free_ranges[off + size] = left;
      b->used += size;
      return {b.get(), off, size};
    }
  }
  MemoryBlock* b = new_block(std::max(size, block_bytes_));
  const std::size_t left = b->size - size;
  b->free_ranges.clear();
  if (left) b->free_ranges[size] = left;
  b->used += size;
  return {b, 0, size};
}

void BlockAllocator::release(const Range& r) {
  MemoryBlock* b = r.block;
  b->used -= r.size;
  auto [it, ok] = b->free_ranges.emplace(r.offset, r.size);
  (void)ok;
  // Coalesce with the next and previous free ranges.
  auto next = std::next(it);
  if (next != b->free_ranges.end() && it->first + it->second == next->first) {
    it->second += next->second;
    b->free_ranges.erase(next);
  }
  if (it != b->free_ranges.begin()) {
    auto prev = std::prev(it);
    if (prev->first + prev->second == it->first) {
      prev->second += it->second;
      b->free_ranges.erase(it);
    }
  }
}

std::size_t BlockAllocator::reserved_bytes() const {
  std::size_t s = 0;
  for (const auto& b : blocks_) s += b->size;
  return s;
}

std::size_t BlockAllocator::used_bytes() const {
  std::size_t s = 0;
  for (const auto& b : blocks_) s += b->used;
  return s;
}

DeviceBuffer::DeviceBuffer(BlockAllocator& alloc, BlockAllocator::Range range, std::size_t bytes,
                           Backend& owner, VkDevice device)
    : alloc_(alloc), range_(range), bytes_(bytes), owner_(owner), device_(device) {}

DeviceBuffer::~DeviceBuffer() {
  for (auto& [key, view] : views_) api().vkDestroyBufferView(device_, view, nullptr);
  alloc_.release(range_);
}

VkBufferView DeviceBuffer::view(VkFormat format, std::size_t offset, std::size_t range) {
  ViewKey key{format, offset, range};
  auto it = views_.find(key);
  if (it != views_.end()) return it->second;
  VkBufferViewCreateInfo vi{};
  vi.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO;
  vi.buffer = range_.block->buffer;
  vi.format = format;
  vi.offset = range_.offset + offset;
  vi.range = range;
  VkBufferView view;
  TL_VK(api().vkCreateBufferView(device_, &vi, nullptr, &view), "vkCreateBufferView");
  views_[key] = view;
  return view;
}

}  // namespace trafficloc::vk
