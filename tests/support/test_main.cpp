// Shared test main: enables the Khronos validation layer for every Vulkan context the tests
// create, and fails the running test when the debug messenger reports a warning or an error.
#include <gtest/gtest.h>

#include <cstdlib>

#include "trafficloc/vk/validation.hpp"

int main(int argc, char** argv) {
  setenv("TRAFFICLOC_VALIDATION", "1", /*overwrite=*/0);
  testing::InitGoogleTest(&argc, argv);
  trafficloc::vk::set_validation_handler([](const std::string& message) {
    ADD_FAILURE() << "Vulkan validation: " << message;
  });
  return RUN_ALL_TESTS();
}
