trafficloc_add_module(vk
  SOURCES
    loader.cpp instance.cpp validation.cpp device_info.cpp memory.cpp pipeline_cache.cpp
    context.cpp profiler.cpp vulkan_backend.cpp gemm_vulkan.cpp device_profile.cpp
  PUBLIC_LIBS trafficloc::core trafficloc::shaders
  PRIVATE_LIBS Vulkan::Headers ${CMAKE_DL_LIBS})
