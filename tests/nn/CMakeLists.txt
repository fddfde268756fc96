trafficloc_add_test(test_nn
  SOURCES test_layers.cpp test_transformer_training.cpp
  LIBS trafficloc::nn trafficloc::tensor trafficloc::cpu trafficloc::vk Eigen3::Eigen)
trafficloc_add_test(test_model_file
  SOURCES test_model_file.cpp
  LIBS trafficloc::nn trafficloc::tensor trafficloc::cpu)
# The Vulkan tests again on the weakest legal device (vulkan-minimum).
trafficloc_add_profile_tests(test_nn vulkan-minimum "TransformerTraining.*")
