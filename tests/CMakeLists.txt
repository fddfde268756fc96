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

trafficloc_add_subfolders()
