#include "vk/pipeline_cache.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>
#include <vector>

#include "trafficloc/vk/error.hpp"
#include "trafficloc/vk/shader_registry.hpp"

namespace trafficloc::vk {

namespace fs = std::filesystem;

VkDescriptorType descriptor_type(BindAs as) {
  switch (as) {
    case BindAs::StorageBuffer: return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    case BindAs::UniformTexelRGBA32F:
    case BindAs::UniformTexelRGBA16F:
    case BindAs::UniformTexelR32F: return VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
  }
  return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

namespace {

std::string default_cache_dir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/trafficloc";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/trafficloc";
  return {};
}

std::string pipeline_key(const Kernel& k, std::span<const BindAs> layout) {
  std::string key = k.name + "|";
  for (uint32_t w : k.spec) key += std::to_string(w) + ",";
  key += '|';
  key += std::to_string(k.local_size_x);
  key += '|';
  for (BindAs b : layout) key += char('0' + int(descriptor_type(b) == VK_DESCRIPTOR_TYPE_STORAGE_BUFFER ? 0 : 1));
  return key;
}

// Whether the SPIR-V declares a specialization constant with that id (OpDecorate ... SpecId id).
bool declares_spec_constant(const ShaderBinary& bin, uint32_t id) {
  const auto* w = reinterpret_cast<const uint32_t*>(bin.code);
  const std::size_t n = bin.size_bytes / 4;
  constexpr uint32_t kOpDecorate = 71, kSpecId = 1;
  for (std::size_t i = 5; i < n;) {
    const uint32_t count = w[i] >> 16, op = w[i] & 0xffffu;
    if (count == 0) break;
    if (op == kOpDecorate && count >= 4 && w[i + 2] == kSpecId && w[i + 3] == id) return true;
    i += count;
  }
  return false;
}

}  // namespace

PipelineCache::PipelineCache(VkDevice device, const DeviceInfo& info, const std::string& cache_dir)
    : device_(device), push_bytes_(std::min<uint32_t>(128, info.max_push_constants_bytes)) {
  std::vector<char> blob;
  std::string dir = cache_dir.empty() ? default_cache_dir() : cache_dir;
  if (dir != "none" && !dir.empty()) {
    file_ = dir + "/pipelines-" + info.uuid + ".bin";
    std::error_code ec;  // a folder in the file's place is no cache (reading it would throw)
    std::ifstream f(file_, std::ios::binary);
    if (f && std::filesystem::is_regular_file(file_, ec))
      blob.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  VkPipelineCacheCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO;
  ci.initialDataSize = blob.size();
  ci.pInitialData = blob.empty() ? nullptr : blob.data();
  // A stale or foreign blob is rejected by the driver's header check; retry empty then.
  if (api().vkCreatePipelineCache(device_, &ci, nullptr, &cache_) != VK_SUCCESS) {
    ci.initialDataSize = 0;
    ci.pInitialData = nullptr;
    TL_VK(api().vkCreatePipelineCache(device_, &ci, nullptr, &cache_), "vkCreatePipelineCache");
    blob.clear();
  }
  loaded_bytes_ = blob.size();
}

PipelineCache::~PipelineCache() {
  try {
    save();
  } catch (...) {
    // A cache that cannot be written only costs start-up time next run.
  }
  for (auto& [key, p] : pipelines_) {
    api().vkDestroyPipeline(device_, p->pipeline, nullptr);
    api().vkDestroyPipelineLayout(device_, p->layout, nullptr);
    api().vkDestroyDescriptorSetLayout(device_, p->set_layout, nullptr);
  }
  api().vkDestroyPipelineCache(device_, cache_, nullptr);
}

void PipelineCache::save() {
  if (file_.empty() || pipelines_.empty()) return;
  size_t n = 0;
  if (api().vkGetPipelineCacheData(device_, cache_, &n, nullptr) != VK_SUCCESS || n <= loaded_bytes_) return;
  std::vector<char> data(n);
  if (api().vkGetPipelineCacheData(device_, cache_, &n, data.data()) != VK_SUCCESS) return;
  std::error_code ec;
  fs::create_directories(fs::path(file_).parent_path(), ec);
  // Write a temporary file and rename it, so a crash never leaves a torn cache.
  const std::string tmp = file_ + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) return;
    f.write(data.data(), static_cast<std::streamsize>(n));
    if (!f) return;
  }
  fs::rename(tmp, file_, ec);
  if (ec) fs::remove(tmp, ec);
}

const Pipeline& PipelineCache::get(const Kernel& kernel, std::span<const BindAs> layout) {
  const std::string key = pipeline_key(kernel, layout);
  if (auto it = pipelines_.find(key); it != pipelines_.end()) return *it->second;

  const ShaderBinary* bin = find_shader(kernel.name);
  if (!bin) throw VulkanError("no shader named '" + kernel.name + "' is embedded in this build");
  // Such a shader would otherwise run with workgroups of one invocation, silently.
  if (!kernel.local_size_x && declares_spec_constant(*bin, kLocalSizeXConstantId))
    throw VulkanError("kernel '" + kernel.name +
                      "' takes its workgroup size from the runtime (TL_LOCAL_SIZE_X_ID) "
                      "but was dispatched without one");

  auto p = std::make_unique<Pipeline>();
  p->label = kernel.name;
  if (!kernel.spec.empty()) {
    p->label += "[";
    for (size_t i = 0; i < kernel.spec.size(); ++i) {
      if (i) p->label += ',';
      p->label += std::to_string(kernel.spec[i]);
    }
    p->label += "]";
  }
  if (kernel.local_size_x) {
    p->label += '/';
    p->label += std::to_string(kernel.local_size_x);
  }
  std::vector<VkDescriptorSetLayoutBinding> bindings(layout.size());
  for (uint32_t i = 0; i < layout.size(); ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType = descriptor_type(layout[i]);
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    p->binding_types.push_back(bindings[i].descriptorType);
  }
  VkDescriptorSetLayoutCreateInfo dl{};
  dl.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  dl.bindingCount = static_cast<uint32_t>(bindings.size());
  dl.pBindings = bindings.data();
  TL_VK(api().vkCreateDescriptorSetLayout(device_, &dl, nullptr, &p->set_layout), "vkCreateDescriptorSetLayout");

  VkPushConstantRange pc{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_};
  VkPipelineLayoutCreateInfo pl{};
  pl.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &p->set_layout;
  pl.pushConstantRangeCount = 1;
  pl.pPushConstantRanges = &pc;
  TL_VK(api().vkCreatePipelineLayout(device_, &pl, nullptr, &p->layout), "vkCreatePipelineLayout");

  VkShaderModuleCreateInfo sm{};
  sm.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  sm.codeSize = bin->size_bytes;
  sm.pCode = reinterpret_cast<const uint32_t*>(bin->code);
  VkShaderModule module;
  TL_VK(api().vkCreateShaderModule(device_, &sm, nullptr, &module), "vkCreateShaderModule");

  // Constants 0, 1, ... from kernel.spec, then the workgroup size the runtime chose.
  std::vector<uint32_t> words = kernel.spec;
  std::vector<VkSpecializationMapEntry> entries(words.size());
  for (uint32_t i = 0; i < entries.size(); ++i) entries[i] = {i, 4 * i, 4};
  if (kernel.local_size_x) {
    entries.push_back({kLocalSizeXConstantId, uint32_t(4 * words.size()), 4});
    words.push_back(kernel.local_size_x);
  }
  VkSpecializationInfo spec{};
  spec.mapEntryCount = static_cast<uint32_t>(entries.size());
  spec.pMapEntries = entries.data();
  spec.dataSize = 4 * words.size();
  spec.pData = words.data();

  VkComputePipelineCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  ci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module;
  ci.stage.pName = "main";
  ci.stage.pSpecializationInfo = words.empty() ? nullptr : &spec;
  ci.layout = p->layout;
  VkResult r = api().vkCreateComputePipelines(device_, cache_, 1, &ci, nullptr, &p->pipeline);
  api().vkDestroyShaderModule(device_, module, nullptr);
  check(r, ("vkCreateComputePipelines (" + kernel.name + ")").c_str());
  return *(pipelines_[key] = std::move(p));
}

}  // namespace trafficloc::vk
