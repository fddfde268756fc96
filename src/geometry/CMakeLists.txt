# Host geometry: point cloud files, tiling, projection, sampling and grouping, ground truth.
# PCL is found here only; its headers are included by point_cloud_io.cpp, voxel_downsample.cpp
# and pcl_fps.cpp (PCL's sampler, the benchmark's baseline).
# Two modules: geometry (tiles, grouping, projection, ground truth: Eigen only, so the edge
# runtime links it) and geometry_io (point cloud files, voxel filtering and the PCL FPS
# reference: everything that needs PCL).
trafficloc_add_module(geometry
  SOURCES
    tiling.cpp
    projection.cpp
    fps.cpp
    grouping.cpp
    tile_groups.cpp
    augmentation.cpp
    correspondences.cpp
    gal_masks.cpp
    ground_height.cpp
  PUBLIC_LIBS Eigen3::Eigen trafficloc::core)

find_package(PCL 1.12 REQUIRED COMPONENTS common io filters)
trafficloc_add_module(geometry_io
  SOURCES point_cloud_io.cpp point_cloud_header.cpp voxel_downsample.cpp pcl_fps.cpp
  PUBLIC_LIBS trafficloc::geometry
  PRIVATE_LIBS ${PCL_LIBRARIES})
target_include_directories(trafficloc_geometry_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(trafficloc_geometry_io PRIVATE ${PCL_DEFINITIONS})
# Debian's PCL is built for baseline x86-64, where Eigen's aligned allocator is plain malloc;
# with -march=native (AVX) Eigen switches to its own aligned malloc, and memory that PCL's
# library allocates would be freed by the other allocator (heap corruption). The translation
# units that use PCL types are therefore built for the same baseline as PCL itself.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(point_cloud_io.cpp voxel_downsample.cpp pcl_fps.cpp
    PROPERTIES COMPILE_OPTIONS "-march=x86-64;-mtune=generic")
endif()
