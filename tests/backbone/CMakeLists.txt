trafficloc_add_test(test_backbone
  SOURCES test_mobilenet_import.cpp
  LIBS trafficloc::backbone trafficloc::nn trafficloc::tensor trafficloc::cpu trafficloc::vk
       nlohmann_json::nlohmann_json)
# The committed model (models/centernet) and the TF.js reference are read from the source tree.
target_compile_definitions(test_backbone PRIVATE TRAFFICLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The Vulkan tests again on the weakest legal device (vulkan-minimum).
trafficloc_add_profile_tests(test_backbone vulkan-minimum "MobileNetImport.VulkanMatchesTfjs")
