trafficloc_add_test(test_tensor
  SOURCES op_cases.cpp test_tensor.cpp test_gradcheck.cpp test_vulkan_ops.cpp test_vulkan_fp16.cpp test_fused_activation.cpp
  LIBS trafficloc::tensor trafficloc::nn trafficloc::cpu trafficloc::vk Eigen3::Eigen)

# Push-constant structs are checked against the shaders' blocks at compile time: a struct larger
# or smaller than the block, or over 128 bytes, must stop the build with the check's message.
foreach(probe IN ITEMS larger:1 smaller:2 over_128_bytes:3)
  string(REPLACE ":" ";" probe "${probe}")
  list(GET probe 0 what)
  list(GET probe 1 case)
  set(target tensor_push_constant_probe_${what})
  add_library(${target} OBJECT EXCLUDE_FROM_ALL push_constant_probe.cpp)
  target_compile_definitions(${target} PRIVATE PROBE_CASE=${case})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src
                                               ${PROJECT_BINARY_DIR}/src/tensor/generated)
  target_link_libraries(${target} PRIVATE trafficloc::tensor trafficloc::vk)
  add_test(NAME tensor.push_constant_${what}_fails_to_compile
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${target})
  if(case EQUAL 3)
    set(message "push constants exceed the 128 bytes")
  else()
    set(message "push-constant struct does not match the size of its shader's push-constant block")
  endif()
  set_tests_properties(tensor.push_constant_${what}_fails_to_compile PROPERTIES
                       PASS_REGULAR_EXPRESSION "${message}")
endforeach()
# The Vulkan tests again on the weakest legal device (vulkan-minimum).
trafficloc_add_profile_tests(test_tensor vulkan-minimum "VulkanOps.*:Ops/VulkanVsCpu.*:FusedActivation.*")
