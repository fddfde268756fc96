# The command line: bad requests end with a readable message and a non-zero exit, not a crash.
set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.sh)
set(usage ${CMAKE_CURRENT_SOURCE_DIR}/expect_usage_error.sh)
set(cli $<TARGET_FILE:trafficloc>)
add_test(NAME cli.unknown_device
  COMMAND ${expect} "no Vulkan device matches 'no-such-gpu'" ${cli} bench gemm --device no-such-gpu)
add_test(NAME cli.unknown_device_env
  COMMAND ${CMAKE_COMMAND} -E env TRAFFICLOC_DEVICE=99 ${expect} "no Vulkan device with index 99" ${cli} bench gemm)
add_test(NAME cli.unknown_command COMMAND ${usage} "unknown command 'frobnicate'" ${cli} frobnicate)
add_test(NAME cli.devices COMMAND ${cli} devices)
add_test(NAME cli.devices_under_a_profile COMMAND ${cli} devices --device-profile vulkan-minimum)
set_tests_properties(cli.devices_under_a_profile PROPERTIES
  PASS_REGULAR_EXPRESSION "capped by profile vulkan-minimum.*128 invocations.*4 storage buffers")
add_test(NAME cli.unknown_device_profile_env
  COMMAND ${CMAKE_COMMAND} -E env TRAFFICLOC_DEVICE_PROFILE=no-such-gpu
          ${expect} "no device profile named 'no-such-gpu'" ${cli} devices)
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
cli_failure(localize_not_a_model "not a trafficloc model file" ${cli} localize --map ${inter}/map.pcd --image ${inter}/images/train_0000.png --hfov 90 --model ${inter}/intersection.json)
add_test(NAME cli.localize_refuses_overwrite
  COMMAND ${usage} "--json ${inter}/intersection.json exists (use --force to overwrite)"
          ${cli} localize --map ${inter}/map.pcd --image ${inter}/images/train_0000.png --json ${inter}/intersection.json)
set_tests_properties(cli.localize_refuses_overwrite PROPERTIES FIXTURES_REQUIRED small_dataset)
cli_failure(eval_unknown_split "no split 'T99'" ${cli} eval --data ${small} --split T99 --model ${inter}/intersection.json)
cli_failure(train_missing_data "dataset|cannot|not found|No such" ${cli} train --data ${small}/none --out ${small}/run)
# A prepared map (map prepare) in place of the point cloud: written once, read back by
# map info and localize; an existing file is kept unless --force; a model is no map.
add_test(NAME cli.map_prepare
  COMMAND ${cli} map prepare --map ${inter}/map.pcd --out ${small}/site.tlmap --force)
set_tests_properties(cli.map_prepare PROPERTIES FIXTURES_REQUIRED small_dataset FIXTURES_SETUP prepared_map
  PASS_REGULAR_EXPRESSION "wrote .*site.tlmap: [0-9]+ tiles of 4096 points")
add_test(NAME cli.map_info COMMAND ${cli} map info ${small}/site.tlmap)
set_tests_properties(cli.map_info PROPERTIES FIXTURES_REQUIRED prepared_map
  PASS_REGULAR_EXPRESSION "input +4096 points, 256 groups")
add_test(NAME cli.localize_prepared_map
  COMMAND ${cli} localize --map ${small}/site.tlmap --image ${inter}/images/train_0000.png --hfov 90 --threads 1)
set_tests_properties(cli.localize_prepared_map PROPERTIES FIXTURES_REQUIRED prepared_map
  PASS_REGULAR_EXPRESSION "verdict +(ok|uncertain|failed)" FAIL_REGULAR_EXPRESSION "error:")
add_test(NAME cli.map_prepare_refuses_overwrite
  COMMAND ${usage} "--out ${small}/site.tlmap exists (use --force to overwrite)"
          ${cli} map prepare --map ${inter}/map.pcd --out ${small}/site.tlmap)
set_tests_properties(cli.map_prepare_refuses_overwrite PROPERTIES FIXTURES_REQUIRED prepared_map)
add_test(NAME cli.localize_map_far_from_prior
  COMMAND ${expect} "no tile within 10 m of the prior" ${cli} localize --map ${small}/site.tlmap
          --image ${inter}/images/train_0000.png --hfov 90 --prior 5000,5000,10)
set_tests_properties(cli.localize_map_far_from_prior PROPERTIES FIXTURES_REQUIRED prepared_map)
# trafficloc-localize, the edge runtime's program: prepared maps only.
set(edge $<TARGET_FILE:trafficloc_localize_edge>)
cli_failure(edge_refuses_a_point_cloud "is not a prepared map .*trafficloc map prepare" ${edge} --map ${inter}/map.pcd
            --image ${inter}/images/train_0000.png --hfov 90)
cli_failure(edge_missing_map "no such file" ${edge} --map ${small}/none.tlmap --image ${inter}/images/train_0000.png --hfov 90)
add_test(NAME cli.edge_usage COMMAND ${usage} "--map and --image are required" ${edge} --hfov 90)
cli_failure(map_info_of_a_model "not a prepared map" ${cli} map info ${PROJECT_SOURCE_DIR}/models/trafficloc_edge.model)
cli_failure(map_info_not_a_file "not a trafficloc model file|no such file|cannot" ${cli} map info ${inter}/intersection.json)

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

# bench startup: a new trafficloc-localize process per run on a prepared map, CPU backend.
add_test(NAME cli.bench_startup_cpu COMMAND ${cli} bench startup --backend cpu --runs 1 --threads 1)
set_tests_properties(cli.bench_startup_cpu PROPERTIES TIMEOUT 300
  PASS_REGULAR_EXPRESSION "\\| cpu \\| [0-9]+ \\| [0-9]+ \\|.*target: CPU start-up [0-9]+ ms"
  FAIL_REGULAR_EXPRESSION "error:")
# bench localize: the whole path on a generated 9-tile map with the shipped model, CPU backend.
add_test(NAME cli.bench_localize_cpu COMMAND ${cli} bench localize --backend cpu --runs 1 --threads 1)
set_tests_properties(cli.bench_localize_cpu PROPERTIES TIMEOUT 300
  PASS_REGULAR_EXPRESSION "total" FAIL_REGULAR_EXPRESSION "error:")
add_test(NAME cli.bench_localize_json COMMAND ${cli} bench localize --backend cpu --runs 1 --threads 1 --json)
set_tests_properties(cli.bench_localize_json PROPERTIES TIMEOUT 300
  PASS_REGULAR_EXPRESSION "\"backend\": \"cpu\"" FAIL_REGULAR_EXPRESSION "error:")
# bench ops --load: one op quiet and beside a busy process, both backends.
add_test(NAME cli.bench_ops_load COMMAND ${cli} bench ops --load --runs 1 --only depthwise_3x3)
set_tests_properties(cli.bench_ops_load PROPERTIES TIMEOUT 300
  PASS_REGULAR_EXPRESSION "cpu loaded.*depthwise_3x3 " FAIL_REGULAR_EXPRESSION "error:")

# Strict command lines: every command rejects an unknown option, a stray argument and a
# malformed value with exit code 2 and one line on stderr naming what it did not understand
# (expect_usage_error.sh), before it reads a file or starts a device.
function(cli_usage name text)
  add_test(NAME cli.usage.${name} COMMAND ${usage} "${text}" ${cli} ${ARGN})
endfunction()
set(nope "unknown option --nope (see --help)")
set(stray "unexpected argument 'stray'")
cli_usage(devices_unknown_option "${nope}" devices --nope)
cli_usage(devices_unknown_profile "--device-profile expects" devices --device-profile no-such-gpu)
cli_usage(map_prepare_needs_files "--map and --out are required" map prepare --out x.tlmap)
cli_usage(map_prepare_bad_prior "--prior expects x,y or x,y,radius" map prepare --map a.pcd --out x.tlmap --prior 1)
cli_usage(devices_stray "unexpected argument 'extra'" devices extra)
cli_usage(devices_single_dash "unknown option -v" devices -v)
cli_usage(synth_unknown_option "${nope}" synth --out x --nope)
cli_usage(synth_stray "${stray}" synth --out x stray)
cli_usage(synth_resolution "--resolution expects WIDTHxHEIGHT" synth --out x --resolution 512x288junk)
cli_usage(synth_seed "--seed expects an integer >= 0, got '-1'" synth --out x --seed -1)
cli_usage(synth_threads "--threads expects an integer in 1..256, got '0'" synth --out x --threads 0)
cli_usage(synth_missing_value "option --out needs a value" synth --out --quiet)
cli_usage(synth_preset "--preset expects small or paper, got 'big'" synth --out x --preset big)
cli_usage(synth_preview_unknown_option "${nope}" synth preview data --nope)
cli_usage(synth_preview_stray "${stray}" synth preview data stray)
cli_usage(synth_preview_images "--images expects an integer in 1..16, got '3x'" synth preview data --images 3x)
cli_usage(synth_preview_no_dataset "expected one DATASET folder" synth preview)
cli_usage(bench_unknown "unknown command 'bench nope' (bench gemm" bench nope)
cli_usage(bench_gemm_unknown_option "${nope}" bench gemm --nope)
cli_usage(bench_gemm_stray "${stray}" bench gemm --runs 1 stray)
cli_usage(bench_gemm_runs "--runs expects an integer >= 1, got '5x'" bench gemm --runs 5x)
cli_usage(bench_gemm_shape "--shapes expects MxNxK shapes, e.g. 1024x1024x1024 (each in 1..65536), got '12x3'" bench gemm --shapes 12x3)
cli_usage(bench_gemm_shape_junk "got '64x64x64junk'" bench gemm --shapes 32x32x32,64x64x64junk)
cli_usage(bench_gemm_twice "option --runs given twice" bench gemm --runs 3 --runs 4)
cli_usage(bench_ops_unknown_option "${nope}" bench ops --nope)
cli_usage(bench_ops_stray "${stray}" bench ops stray)
cli_usage(bench_ops_threads "--threads expects an integer in 0..256, got '-3'" bench ops --threads -3)
cli_usage(bench_ops_only "--only expects a comma-separated list, got 'gemm,'" bench ops --only gemm,)
cli_usage(bench_localize_unknown_option "${nope}" bench localize --nope)
cli_usage(bench_localize_stray "${stray}" bench localize stray)
cli_usage(bench_localize_backend "--backend expects cpu, vulkan or both, got 'gpu'" bench localize --backend gpu)
cli_usage(bench_localize_runs "--runs expects an integer >= 1, got '0'" bench localize --runs 0)
cli_usage(demo_unknown_option "${nope}" demo --nope)
cli_usage(demo_stray "${stray}" demo stray)
cli_usage(demo_every "--every expects an integer >= 1, got '0'" demo --every 0)
cli_usage(bench_pose_unknown_option "${nope}" bench pose --nope)
cli_usage(bench_pose_stray "${stray}" bench pose stray)
cli_usage(bench_pose_seed "--seed expects an integer >= 0, got '1.5'" bench pose --seed 1.5)
cli_usage(bench_model_unknown_option "${nope}" bench model --nope)
cli_usage(bench_model_stray "${stray}" bench model stray)
cli_usage(bench_model_profile_json "--profile prints kernel tables and does not combine with --json" bench model --profile --json)
cli_usage(bench_model_backends "--backends expects a comma-separated list of cpu or vulkan, got 'gpu'" bench model --backends cpu,gpu)
cli_usage(train_unknown_option "${nope}" train --data d --out o --nope)
cli_usage(train_stray "${stray}" train --data d --out o stray)
cli_usage(train_lr "--lr expects a number > 0, got 'abc'" train --data d --out o --lr abc)
cli_usage(train_lr_zero "--lr expects a number > 0, got '0'" train --data d --out o --lr 0)
cli_usage(train_lr_nan "--lr expects a number > 0, got 'nan'" train --data d --out o --lr nan)
cli_usage(train_max_steps "--max-steps expects an integer >= 0, got '-1'" train --data d --out o --max-steps -1)
cli_usage(train_epochs "--epochs expects an integer >= 1, got '2.5'" train --data d --out o --epochs 2.5)
cli_usage(train_preset "--preset expects edge or paper, got 'huge'" train --data d --out o --preset huge)
cli_usage(train_plot_unknown_option "${nope}" train plot run --nope)
cli_usage(train_plot_stray "${stray}" train plot run stray)
cli_usage(train_plot_missing_value "option --out needs a value" train plot run --out)
set(loc localize --map m.pcd --image i.png)
cli_usage(localize_unknown_option "${nope}" ${loc} --nope)
cli_usage(localize_stray "${stray}" ${loc} stray)
cli_usage(localize_prior "--prior expects comma-separated numbers, got '1,2,x'" ${loc} --prior 1,2,x)
cli_usage(localize_intrinsics "--intrinsics expects comma-separated numbers, got '1,2,x,4'" ${loc} --intrinsics 1,2,x,4)
cli_usage(localize_hfov "--hfov expects a number in [1, 179], got '90deg'" ${loc} --hfov 90deg)
cli_usage(localize_hfov_zero "--hfov expects a number in [1, 179], got '0'" ${loc} --hfov 0)
cli_usage(localize_hfov_180 "--hfov expects a number in [1, 179], got '180'" ${loc} --hfov 180)
cli_usage(localize_reprojection_threshold "--reprojection-threshold expects a number in [0, 100], got '1e300'" ${loc} --reprojection-threshold 1e300)
cli_usage(localize_top_tiles "--top-tiles expects an integer >= 1, got '0'" ${loc} --top-tiles 0)
cli_usage(localize_max_roll "--max-roll expects a number in [0, 180], got '-1'" ${loc} --max-roll -1)
cli_usage(localize_height_range "--min-height 10 is above --max-height 3" ${loc} --min-height 10 --max-height 3)
cli_usage(localize_pitch_range "--min-pitch 40 is above --max-pitch 20" ${loc} --min-pitch 40 --max-pitch 20)
cli_usage(localize_pose_choice "--pose-choice expects score or inliers, got 'best'" ${loc} --pose-choice best)
cli_usage(eval_unknown_option "${nope}" eval --data d --nope)
cli_usage(eval_stray "${stray}" eval --data d stray)
cli_usage(eval_every "--every expects an integer >= 1, got '0'" eval --data d --every 0)
cli_usage(eval_focal "--focal expects gt or estimated, got 'maybe'" eval --data d --focal maybe)
cli_usage(eval_compare_one_folder "expected two eval --out folders" eval compare only_one)
cli_usage(eval_compare_bootstrap "--bootstrap expects an integer in 1..1000000, got '0'" eval compare a b --bootstrap 0)
cli_usage(eval_matches_unknown_option "${nope}" eval matches --data d --nope)
cli_usage(eval_matches_stray "${stray}" eval matches --data d stray)
cli_usage(eval_matches_threshold "--frustum-threshold expects a number in [0, 1], got '1.5'" eval matches --data d --frustum-threshold 1.5)
cli_usage(profile_unknown_option "${nope}" profile --map m.pcd --image i.png --nope)
cli_usage(profile_stray "${stray}" profile --map m.pcd --image i.png stray)
cli_usage(profile_hfov "--hfov expects a number in [1, 179], got '90deg'" profile --map m.pcd --image i.png --hfov 90deg)
cli_usage(model_unknown "unknown command 'model nope' (model info" model nope)
cli_usage(model_info_unknown_option "${nope}" model info file.model --nope)
cli_usage(model_info_stray "${stray}" model info file.model stray)
cli_usage(model_info_no_file "expected one model file" model info)
cli_usage(model_convert_unknown_option "${nope}" model convert --in a --out b --nope)
cli_usage(model_convert_stray "${stray}" model convert --in a --out b stray)
cli_usage(model_convert_flag_value "option --fp16 takes no value" model convert --in a --out b --fp16=yes)
cli_usage(model_convert_out_folder "folder no/such does not exist" model convert --in a --out no/such/b.model)

# A failed command leaves no partial output (synth, localize, train), and removes nothing that
# was there before.
add_test(NAME cli.failed_runs_leave_nothing
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/failed_runs_leave_nothing.sh ${cli} ${CMAKE_CURRENT_BINARY_DIR}/failed_runs
          ${small} ${inter}/intersection.json)
set_tests_properties(cli.failed_runs_leave_nothing PROPERTIES FIXTURES_REQUIRED small_dataset)

# Nothing a user wrote is replaced without being asked (demo --force, synth preview), and a split
# with a missing intersection is not silently a smaller table (eval).
add_test(NAME cli.user_data_is_kept
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/user_data_is_kept.sh ${cli} ${CMAKE_CURRENT_BINARY_DIR}/user_data ${small})
set_tests_properties(cli.user_data_is_kept PROPERTIES FIXTURES_REQUIRED small_dataset TIMEOUT 600)

# eval compare: two evaluations side by side (hand-written images CSVs).
add_test(NAME cli.eval_compare COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eval_compare.sh ${cli} ${CMAKE_CURRENT_BINARY_DIR}/eval_compare)

add_test(NAME cli.localize_refusals
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/localize_refusals.sh ${cli} ${CMAKE_CURRENT_BINARY_DIR}/refusals ${inter}/map.pcd
          ${inter}/images/train_0000.png)
set_tests_properties(cli.localize_refusals PROPERTIES FIXTURES_REQUIRED small_dataset)

# The parser itself: strict numbers, lists and sizes, positional counts, staged outputs.
trafficloc_add_test(test_cli_args SOURCES test_args.cpp ${PROJECT_SOURCE_DIR}/apps/args.cpp LABELS cli)
target_include_directories(test_cli_args PRIVATE ${PROJECT_SOURCE_DIR}/apps)
