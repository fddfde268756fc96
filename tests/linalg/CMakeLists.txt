trafficloc_add_test(test_gemm SOURCES test_gemm.cpp LIBS trafficloc::cpu trafficloc::vk LABELS "linalg;vulkan")
# The Vulkan tests again on the weakest legal device (vulkan-minimum).
trafficloc_add_profile_tests(test_gemm vulkan-minimum "*")
