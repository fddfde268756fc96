# The command line: bad requests end with a readable message and a non-zero exit, not a crash.
set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.sh)
set(cli $<TARGET_FILE:trafficloc>)
add_test(NAME cli.unknown_device
  COMMAND ${expect} "no Vulkan device matches 'no-such-gpu'" ${cli} bench gemm --device no-such-gpu)
add_test(NAME cli.unknown_device_env
  COMMAND ${CMAKE_COMMAND} -E env TRAFFICLOC_DEVICE=99 ${expect} "no Vulkan device with index 99" ${cli} bench gemm)
add_test(NAME cli.unknown_command COMMAND ${expect} "unknown command" ${cli} frobnicate)
add_test(NAME cli.bad_option COMMAND ${expect} "unknown option --nope" ${cli} bench gemm --nope)
add_test(NAME cli.bad_shape COMMAND ${expect} "bad shape" ${cli} bench gemm --shapes 12x3)
add_test(NAME cli.devices COMMAND ${cli} devices)
set_tests_properties(cli.devices PROPERTIES PASS_REGULAR_EXPRESSION "llvmpipe")
add_test(NAME cli.bench_gemm_json COMMAND ${cli} bench gemm --json --runs 1 --shapes 33x65x17,64x64x64)
set_tests_properties(cli.bench_gemm_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"backend\": \"vulkan\".*\"backend\": \"cpu\""
  ENVIRONMENT "TRAFFICLOC_VALIDATION=1")
add_test(NAME cli.no_vulkan_loader
  COMMAND ${CMAKE_COMMAND} -E env TRAFFICLOC_VULKAN_LOADER=/nonexistent/libvulkan.so.1
          ${expect} "no Vulkan loader found" ${cli} devices)
add_test(NAME cli.no_vulkan_device
  COMMAND ${CMAKE_COMMAND} -E env VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json
          ${expect} "no Vulkan device|no Vulkan 1.2 driver" ${cli} bench gemm)
