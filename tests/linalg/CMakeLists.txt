trafficloc_add_test(test_gemm SOURCES test_gemm.cpp LIBS trafficloc::cpu trafficloc::vk LABELS "linalg;vulkan")
