find_package(nlohmann_json 3 REQUIRED)
trafficloc_add_test(test_vk_runtime SOURCES test_runtime.cpp
  LIBS trafficloc::vk nlohmann_json::nlohmann_json LABELS "vulkan")
# The flush test records a host-signalled event wait into the batch: it needs the runtime's
# internal headers.
target_include_directories(test_vk_runtime PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(test_vk_runtime PRIVATE Vulkan::Headers)
trafficloc_add_test(test_vk_device_profile SOURCES test_device_profile.cpp LIBS trafficloc::vk LABELS "vulkan")
# The Vulkan tests again on the weakest legal device (vulkan-minimum).
trafficloc_add_profile_tests(test_vk_runtime vulkan-minimum "*")
