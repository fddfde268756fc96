#pragma once
// Compute pipelines created on first use and kept, keyed by kernel name, specialization
// constants and binding layout; backed by a VkPipelineCache saved in the user's cache
// directory (it makes start-up fast on real GPUs; on lavapipe Mesa's own shader cache does).
#include <memory>
#include <span>
#include <string>
#include <unordered_map>

#include "trafficloc/vk/context.hpp"
#include "vk/loader.hpp"

namespace trafficloc::vk {

struct Pipeline {
  std::string label;  // "linalg/gemm_texel[8,16]" for the profiler
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  std::vector<VkDescriptorType> binding_types;
};

class PipelineCache {
 public:
  PipelineCache(VkDevice device, const DeviceInfo& info, const std::string& cache_dir);
  ~PipelineCache();
  const Pipeline& get(const Kernel& kernel, std::span<const BindAs> layout);
  std::size_t size() const { return pipelines_.size(); }
  const std::string& cache_file() const { return file_; }

 private:
  void save();
  VkDevice device_;
  uint32_t push_bytes_;
  VkPipelineCache cache_ = VK_NULL_HANDLE;
  std::string file_;
  std::size_t loaded_bytes_ = 0;
  std::unordered_map<std::string, std::unique_ptr<Pipeline>> pipelines_;
};

VkDescriptorType descriptor_type(BindAs as);

}  // namespace trafficloc::vk
