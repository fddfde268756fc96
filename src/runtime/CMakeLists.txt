# The edge runtime: one shared library, libtrafficloc, made of the modules the localization path
# needs (network, Vulkan and CPU backends, geometry without PCL, PnP, image files, prepared
# maps) and nothing else: no PCL, Embree, generator, dataset or training code. `cmake --install`
# installs it with its headers, the shipped model and backbone, the small `trafficloc-localize`
# executable (apps/edge), a CMake package config (find_package(trafficloc) ->
# trafficloc::runtime) and a pkg-config file (trafficloc.pc). docs/edge_runtime.md.
set(runtime_modules core cpu vk shaders tensor nn backbone model geometry pose image_io localize)
set(runtime_archives "")
foreach(module ${runtime_modules})
  list(APPEND runtime_archives "$<TARGET_FILE:trafficloc_${module}>")
endforeach()

add_library(trafficloc_runtime SHARED runtime_version.cpp)
add_library(trafficloc::runtime ALIAS trafficloc_runtime)
foreach(module ${runtime_modules})
  add_dependencies(trafficloc_runtime trafficloc_${module})
endforeach()
target_compile_definitions(trafficloc_runtime PRIVATE TRAFFICLOC_VERSION="${PROJECT_VERSION}"
                           # The layout of the Eigen members of the API's structs (see the top level).
                           INTERFACE EIGEN_MAX_ALIGN_BYTES=16)
target_include_directories(trafficloc_runtime PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Every object of the module archives goes in (a program may call any of the API), and an
# undefined symbol fails the link here rather than in a user's program.
target_link_options(trafficloc_runtime PRIVATE "LINKER:--whole-archive" ${runtime_archives}
                    "LINKER:--no-whole-archive" "LINKER:--no-undefined")
target_link_libraries(trafficloc_runtime PUBLIC Eigen3::Eigen
                      PRIVATE opencv_core opencv_imgproc opencv_imgcodecs ${OpenCV_LIBS} Threads::Threads ${CMAKE_DL_LIBS})
set_target_properties(trafficloc_runtime PROPERTIES OUTPUT_NAME trafficloc EXPORT_NAME runtime
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

include(CMakePackageConfigHelpers)
set(cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/trafficloc")
install(TARGETS trafficloc_runtime EXPORT trafficlocTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/trafficloc" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT runtime)
install(FILES "${PROJECT_SOURCE_DIR}/models/trafficloc_edge.model" "${PROJECT_SOURCE_DIR}/models/trafficloc_edge.json"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/trafficloc/models" COMPONENT runtime)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/models/centernet" DESTINATION "${CMAKE_INSTALL_DATADIR}/trafficloc/models"
        COMPONENT runtime)
install(EXPORT trafficlocTargets NAMESPACE trafficloc:: DESTINATION ${cmake_dir} COMPONENT runtime)
configure_package_config_file(trafficlocConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/trafficlocConfig.cmake"
                              INSTALL_DESTINATION ${cmake_dir})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/trafficlocConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/trafficlocConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/trafficlocConfigVersion.cmake"
        DESTINATION ${cmake_dir} COMPONENT runtime)
file(RELATIVE_PATH pc_to_prefix "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
configure_file(trafficloc.pc.in "${CMAKE_CURRENT_BINARY_DIR}/trafficloc.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/trafficloc.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig"
        COMPONENT runtime)
