find_package(nlohmann_json 3 REQUIRED)
trafficloc_add_test(test_vk_runtime SOURCES test_runtime.cpp
  LIBS trafficloc::vk nlohmann_json::nlohmann_json LABELS "vulkan")
