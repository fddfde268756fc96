# The `trafficloc` command line: one file per subcommand (cmd_*.cpp), each registering itself
# with TRAFFICLOC_COMMAND (command.hpp). New files are picked up at configure time.
file(GLOB app_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(trafficloc ${app_sources})
get_property(modules GLOBAL PROPERTY TRAFFICLOC_MODULES)
target_link_libraries(trafficloc PRIVATE ${modules} Eigen3::Eigen nlohmann_json::nlohmann_json)
set_target_properties(trafficloc PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
add_subdirectory(edge)
