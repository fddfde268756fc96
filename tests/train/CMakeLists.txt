trafficloc_add_test(test_train
  SOURCES train_fixture.cpp test_overfit.cpp test_losses.cpp test_training_sample.cpp test_network.cpp
          test_grad_clip.cpp test_vulkan_training.cpp test_colour_jitter.cpp test_trainer_resume.cpp test_fine_context.cpp test_refine_blocks.cpp
  LIBS trafficloc::train trafficloc::localize trafficloc::sim trafficloc::cpu trafficloc::vk nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
# The Vulkan tests again on the weakest legal device (vulkan-minimum).
trafficloc_add_profile_tests(test_train vulkan-minimum
  "GradClip.VulkanAgreesWithCpu:Network.SavedModelLoadsBackAndBackendsAgree:VulkanTraining.*:FineContext.BackendsAgreeOnceTrained:RefineBlocks.BackendsAgreeOnceTrained")
