#pragma once
// Sub-allocation of buffers from large memory blocks: one VkDeviceMemory and one VkBuffer per
// block, buffers are (block, offset, size) ranges, so creating a tensor costs no Vulkan call.
#include <cstddef>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include "trafficloc/core/backend.hpp"
#include "vk/loader.hpp"

namespace trafficloc::vk {

struct MemoryBlock {
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkBuffer buffer = VK_NULL_HANDLE;
  std::size_t size = 0;
  unsigned char* mapped = nullptr;    // host pointer for host-visible blocks
  std::map<std::size_t, std::size_t> free_ranges;  // offset -> size, coalesced
  std::size_t used = 0;
};

class BlockAllocator {
 public:
  // `required` / `preferred`: memory property flags for the memory type.
  BlockAllocator(VkDevice device, VkPhysicalDevice pd, VkMemoryPropertyFlags required,
                 VkMemoryPropertyFlags preferred, std::size_t block_bytes, std::size_t alignment,
                 const char* what);
  ~BlockAllocator();
  BlockAllocator(const BlockAllocator&) = delete;
  BlockAllocator& operator=(const BlockAllocator&) = delete;

  struct Range {
    MemoryBlock* block;
    std::size_t offset;
    std::size_t size;
  };
  Range allocate(std::size_t bytes);
  void release(const Range& r);

  bool host_visible() const { return host_visible_; }
  std::size_t reserved_bytes() const;
  std::size_t used_bytes() const;

 private:
  MemoryBlock* new_block(std::size_t bytes);
  VkDevice device_;
  uint32_t memory_type_ = 0;
  bool host_visible_ = false;
  std::size_t block_bytes_, alignment_;
  const char* what_;
  std::vector<std::unique_ptr<MemoryBlock>> blocks_;
};

struct ContextImplFwd;

// A trafficloc::Buffer living in a block. Texel views of it are created on demand and cached.
class DeviceBuffer final : public Buffer {
 public:
  DeviceBuffer(BlockAllocator& alloc, BlockAllocator::Range range, std::size_t bytes,
               Backend& owner, VkDevice device);
  ~DeviceBuffer() override;

  std::size_t size_bytes() const override { return bytes_; }
  Backend& backend() const override { return owner_; }
  void* host_data() const override {
    return range_.block->mapped && alloc_.host_visible() ? range_.block->mapped + range_.offset : nullptr;
  }

  const BlockAllocator& allocator() const { return alloc_; }
  VkBuffer vk_buffer() const { return range_.block->buffer; }
  std::size_t block_offset() const { return range_.offset; }
  VkBufferView view(VkFormat format, std::size_t offset, std::size_t range);

  int pending_uses = 0;  // recorded or in-flight batches that reference this buffer

 private:
  BlockAllocator& alloc_;
  BlockAllocator::Range range_;
  std::size_t bytes_;
  Backend& owner_;
  VkDevice device_;
  struct ViewKey {
    VkFormat format;
    std::size_t offset, range;
    bool operator<(const ViewKey& o) const {
      return std::tie(format, offset, range) < std::tie(o.format, o.offset, o.range);
    }
  };
  std::map<ViewKey, VkBufferView> views_;
};

}  // namespace trafficloc::vk
