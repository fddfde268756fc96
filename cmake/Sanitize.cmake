# Instrumentation for the whole project, chosen by two options of the top-level CMakeLists.txt
# (docs/fuzzing.md):
#   TRAFFICLOC_SANITIZE  AddressSanitizer + UndefinedBehaviorSanitizer on every target (gcc or
#                        clang); any undefined behaviour aborts the program (no recovery), so a
#                        test that triggers one fails.
#   TRAFFICLOC_FUZZ      clang only: every target is compiled with the fuzzer's coverage
#                        instrumentation and ASan + UBSan, and tests/fuzz builds the libFuzzer
#                        executables (fuzz_*) next to the normal tests.
# Libraries from the system (PCL, OpenCV, Mesa) are not instrumented; their bugs show as
# crashes, not as reports.
if(TRAFFICLOC_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "TRAFFICLOC_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)")
endif()

set(trafficloc_sanitizers "")
if(TRAFFICLOC_SANITIZE OR TRAFFICLOC_FUZZ)
  set(trafficloc_sanitizers "address,undefined")
endif()

if(trafficloc_sanitizers)
  set(trafficloc_sanitize_flags -fsanitize=${trafficloc_sanitizers} -fno-sanitize-recover=all
                                -fno-omit-frame-pointer -g)
  # Bounds of std::vector and friends checked too (libstdc++'s assertions).
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
  # Under ASan, Eigen stops trusting malloc's 16-byte alignment (__SANITIZE_ADDRESS__) and
  # allocates with its own offset scheme, while PCL's uninstrumented libraries keep plain
  # malloc: a point cloud allocated on one side and freed on the other is a bad free. glibc's
  # malloc is 16-byte aligned, which is all EIGEN_MAX_ALIGN_BYTES=16 asks.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_compile_options(${trafficloc_sanitize_flags})
  add_link_options(-fsanitize=${trafficloc_sanitizers})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # clang links its ASan runtime statically, and --exclude-libs,ALL (top-level CMakeLists.txt)
    # would then hide its malloc and free from the shared libraries: VTK's initialisers (through
    # PCL) free with glibc what ASan allocated. The shared runtime (gcc's default) keeps one heap.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libclang_rt.asan-x86_64.so
                    OUTPUT_VARIABLE trafficloc_asan_so OUTPUT_STRIP_TRAILING_WHITESPACE)
    get_filename_component(trafficloc_asan_dir "${trafficloc_asan_so}" DIRECTORY)
    add_link_options(-shared-libasan LINKER:-rpath,${trafficloc_asan_dir})
  endif()
endif()
if(TRAFFICLOC_FUZZ)
  # Coverage feedback for libFuzzer in every library; only the fuzz_* executables link the
  # fuzzer's main (tests/fuzz/CMakeLists.txt). -O1 as libFuzzer advises: much quicker to build
  # than -O3 and it keeps the instrumentation close to the source (it overrides -O3).
  add_compile_options(-fsanitize=fuzzer-no-link -O1)
endif()
