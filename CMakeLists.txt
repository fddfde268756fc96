cmake_minimum_required(VERSION 3.22)
project(trafficloc VERSION 0.1.0 DESCRIPTION "Traffic camera localization in LiDAR maps" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRAFFICLOC_BUILD_TESTS "Build the test suite" ON)
option(TRAFFICLOC_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(TRAFFICLOC_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TRAFFICLOC_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; see docs/fuzzing.md)" OFF)

if(TRAFFICLOC_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-march=native>)
endif()
# Debian's PCL is built for baseline x86-64, where Eigen aligns to 16 bytes and allocates with
# plain malloc. Code built with -march=native would otherwise align to 64 bytes, change the
# layout of Eigen members and use Eigen's own aligned malloc, and memory or objects crossing into
# PCL would then be freed or read the wrong way (heap corruption). One alignment everywhere.
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)
# And keep the executables from exporting the Eigen (and other template) code of our static
# libraries: PCL's shared libraries would otherwise bind to our copies instead of their own.
# (Executables only: the runtime's shared library exists to export its code; it links no PCL.)
string(APPEND CMAKE_EXE_LINKER_FLAGS " -Wl,--exclude-libs,ALL")
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false positives inside Eigen's AVX-512 kernels.
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wno-maybe-uninitialized>)
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(Sanitize)
include(Dependencies)
include(Modules)
include(Shaders)

add_subdirectory(shaders)
add_subdirectory(src)
add_subdirectory(apps)

if(TRAFFICLOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRAFFICLOC_FUZZ AND NOT TRAFFICLOC_BUILD_TESTS)
  message(FATAL_ERROR "TRAFFICLOC_FUZZ builds tests/fuzz: it needs TRAFFICLOC_BUILD_TESTS=ON")
endif()
