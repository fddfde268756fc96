# The parsers a user's file reaches, as plain entry functions, their generated seed corpus
# (trafficloc_fuzz_seeds) and a deterministic replay of the seeds in the test suite. With
# -DTRAFFICLOC_FUZZ=ON (clang), one libFuzzer executable per target: fuzz/fuzz_<target> in the
# build folder. docs/fuzzing.md has the commands.
find_package(PCL 1.12 REQUIRED COMPONENTS common io)

# The data-file targets need only geometry and io; the network-file targets the network code.
add_library(trafficloc_fuzz_files STATIC entry_support.cpp entries_files.cpp seeds_files.cpp)
target_include_directories(trafficloc_fuzz_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(trafficloc_fuzz_files SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(trafficloc_fuzz_files PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(trafficloc_fuzz_files PUBLIC trafficloc::geometry trafficloc::io
                      PRIVATE ${PCL_LIBRARIES} opencv_core opencv_imgcodecs)
# PCL's headers, as in src/geometry: the baseline ISA its shared libraries were built for.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(entry_support.cpp seeds_files.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64;-mtune=generic")
endif()

add_library(trafficloc_fuzz_models STATIC entries_models.cpp seeds_models.cpp)
target_link_libraries(trafficloc_fuzz_models
  PUBLIC trafficloc_fuzz_files trafficloc::nn trafficloc::model trafficloc::backbone trafficloc::cpu
         trafficloc::localize nlohmann_json::nlohmann_json)

add_executable(trafficloc_fuzz_seeds make_seeds.cpp targets.cpp)
target_link_libraries(trafficloc_fuzz_seeds PRIVATE trafficloc_fuzz_models)

trafficloc_add_test(test_fuzz_replay
  SOURCES test_fuzz_replay.cpp targets.cpp
  LIBS trafficloc_fuzz_models
  LABELS fuzz)
target_compile_definitions(test_fuzz_replay PRIVATE TRAFFICLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TRAFFICLOC_FUZZ)
  add_executable(trafficloc_fuzz_file_seeds make_seeds.cpp)
  target_compile_definitions(trafficloc_fuzz_file_seeds PRIVATE TRAFFICLOC_FUZZ_FILE_SEEDS_ONLY)
  target_link_libraries(trafficloc_fuzz_file_seeds PRIVATE trafficloc_fuzz_files)
  foreach(target pcd ply image dataset_json model_file tfjs)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    if(target STREQUAL "model_file" OR target STREQUAL "tfjs")
      target_link_libraries(fuzz_${target} PRIVATE trafficloc_fuzz_models)
    else()
      target_link_libraries(fuzz_${target} PRIVATE trafficloc_fuzz_files)
    endif()
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
  endforeach()
endif()
