trafficloc_add_test(test_tensor
  SOURCES op_cases.cpp test_tensor.cpp test_gradcheck.cpp test_vulkan_ops.cpp
  LIBS trafficloc::tensor trafficloc::nn trafficloc::cpu trafficloc::vk Eigen3::Eigen)
