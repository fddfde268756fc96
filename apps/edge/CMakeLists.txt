# trafficloc-localize: the localize command over the edge runtime's shared library alone
# (prepared maps, no point cloud readers), installed beside it.
add_executable(trafficloc_localize_edge trafficloc_localize.cpp ../args.cpp ../backend_choice.cpp
               ../localize_command.cpp ../localize_options.cpp ../localize_report.cpp)
target_include_directories(trafficloc_localize_edge PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(trafficloc_localize_edge PRIVATE trafficloc::runtime nlohmann_json::nlohmann_json)
set_target_properties(trafficloc_localize_edge PROPERTIES OUTPUT_NAME trafficloc-localize
                      RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}"
                      INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS trafficloc_localize_edge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
