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

# localize / eval / train: a small generated dataset is the fixture (map, images, poses).
set(small ${CMAKE_CURRENT_BINARY_DIR}/small_dataset)
set(inter ${small}/old_town_02)
add_test(NAME cli.fixture_small_dataset
  COMMAND ${CMAKE_COMMAND} -E env ${cli} synth --preset small --seed 2 --only old_town_02,old_town_01 --quiet --overwrite --out ${small})
set_tests_properties(cli.fixture_small_dataset PROPERTIES FIXTURES_SETUP small_dataset)
function(cli_failure name pattern)
  add_test(NAME cli.${name} COMMAND ${expect} "${pattern}" ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES FIXTURES_REQUIRED small_dataset)
endfunction()
cli_failure(localize_missing_map "no such file" ${cli} localize --map ${small}/none.pcd --image ${inter}/images/train_0000.png --hfov 90)
cli_failure(localize_not_an_image "cannot read image" ${cli} localize --map ${inter}/map.pcd --image ${inter}/intersection.json --hfov 90)
cli_failure(localize_bad_focal "positive focal" ${cli} localize --map ${inter}/map.pcd --image ${inter}/images/train_0000.png --intrinsics 0,100,10,10)
cli_failure(localize_principal_point_outside "principal point" ${cli} localize --map ${inter}/map.pcd --image ${inter}/images/train_0000.png --intrinsics 100,100,9000,10)
cli_failure(localize_malformed_intrinsics "comma-separated numbers" ${cli} localize --map ${inter}/map.pcd --image ${inter}/images/train_0000.png --intrinsics 1,2,x,4)
cli_failure(localize_not_a_model "not a trafficloc model file" ${cli} localize --map ${inter}/map.pcd --image ${inter}/images/train_0000.png --hfov 90 --model ${inter}/intersection.json)
cli_failure(localize_stray_argument "unexpected argument" ${cli} localize --map ${inter}/map.pcd --image ${inter}/images/train_0000.png stray)
cli_failure(localize_refuses_overwrite "exists" ${cli} localize --map ${inter}/map.pcd --image ${inter}/images/train_0000.png --json ${inter}/intersection.json)
cli_failure(eval_bad_focal "expects gt or estimated" ${cli} eval --data ${small} --focal maybe)
cli_failure(eval_unknown_split "no split 'T99'" ${cli} eval --data ${small} --split T99 --model ${inter}/intersection.json)
cli_failure(train_missing_data "dataset|cannot|not found|No such" ${cli} train --data ${small}/none --out ${small}/run)
cli_failure(train_bad_preset "unknown model preset" ${cli} train --data ${small} --out ${small}/run --preset huge)
# The shipped default model (no --model) loads and runs the whole localization path on a
# generated image (its accuracy is in docs/accuracy.md, not asserted here).
add_test(NAME cli.localize_with_default_model
  COMMAND ${cli} localize --map ${inter}/map.pcd --image ${inter}/images/train_0000.png --hfov 90 --threads 1)
set_tests_properties(cli.localize_with_default_model PROPERTIES FIXTURES_REQUIRED small_dataset
  PASS_REGULAR_EXPRESSION "verdict +(ok|uncertain|failed)" FAIL_REGULAR_EXPRESSION "error:")
# The README's main job, on 3 of the 288 test cameras: generates the intersection, localizes
# with the default model, prints a line per camera and the summary.
add_test(NAME cli.demo
  COMMAND ${cli} demo --out ${CMAKE_CURRENT_BINARY_DIR}/demo --every 96 --threads 1)
set_tests_properties(cli.demo PROPERTIES TIMEOUT 600
  PASS_REGULAR_EXPRESSION "test_0192.*registered \\(RRE < 10 deg, RTE < 5 m\\): [0-3] of 3 cameras"
  FAIL_REGULAR_EXPRESSION "error:")
