# The localization path: ground-truth-free ranking and pose, eval's numbers, the localize JSON,
# a tiny trained network recovering a known pose (fixture: localize_fixture.cpp), a dataset
# written as another tool would (own names, x y z maps, no depth, no tiles) through eval, and
# the path on Vulkan against the CPU backend.
trafficloc_add_test(test_localize
  SOURCES localize_fixture.cpp test_ground_truth_free.cpp test_eval_summary.cpp test_localize_json.cpp
          test_trained_tiny.cpp test_foreign_dataset.cpp test_verdict.cpp test_pose_score.cpp test_guided_matching.cpp test_vulkan_localize.cpp
          test_map_file.cpp test_pose_floor.cpp test_eval_comparison.cpp
          ${PROJECT_SOURCE_DIR}/tests/train/train_fixture.cpp
          ${PROJECT_SOURCE_DIR}/apps/localize_report.cpp
  LIBS trafficloc::localize trafficloc::evaluation trafficloc::train trafficloc::sim trafficloc::cpu trafficloc::vk nlohmann_json::nlohmann_json
  LABELS localize)
target_include_directories(test_localize PRIVATE ${PROJECT_SOURCE_DIR}/apps)
# test_vulkan_localize.cpp runs the shipped model on Vulkan against the CPU backend.
target_compile_definitions(test_localize PRIVATE
  TRAFFICLOC_SHIPPED_MODEL="${PROJECT_SOURCE_DIR}/models/trafficloc_edge.model")

# The Vulkan tests again on the weakest legal device (vulkan-minimum).
trafficloc_add_profile_tests(test_localize vulkan-minimum "VulkanLocalize.*")
