# Unit and end-to-end tests, one folder per module. Every test executable links the shared
# main (tests/support/test_main.cpp), which turns on the Vulkan validation layer and fails the
# test during which a validation message is reported.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(trafficloc_test_main STATIC support/test_main.cpp)
target_link_libraries(trafficloc_test_main PUBLIC GTest::gtest trafficloc::vk)
target_include_directories(trafficloc_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# trafficloc_add_test(<name> SOURCES ... [LIBS ...] [LABELS ...])
function(trafficloc_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE trafficloc_test_main ${ARG_LIBS})
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "TRAFFICLOC_VALIDATION=1" LABELS "${ARG_LABELS}")
endfunction()

# trafficloc_add_profile_tests(<target> <profile> <gtest filter>): the Vulkan tests of a test
# executable once more, with the limits the runtime plans with capped to a device profile
# (include/trafficloc/vk/device_profile.hpp), so CI checks the weakest legal device on lavapipe.
# (One variable and one label: discovery would split a list. The shared main turns validation on.)
function(trafficloc_add_profile_tests target profile filter)
  gtest_discover_tests(${target}
    DISCOVERY_TIMEOUT 60
    TEST_SUFFIX ".${profile}"
    TEST_FILTER "${filter}"
    PROPERTIES ENVIRONMENT "TRAFFICLOC_DEVICE_PROFILE=${profile}" LABELS "${profile}")
endfunction()

trafficloc_add_subfolders()
