# trafficloc_add_module(<name> SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# Defines the static library trafficloc_<name> (alias trafficloc::<name>) with the public
# headers in include/ and registers it so the CLI and the tests link every module.
function(trafficloc_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(target trafficloc_${name})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(trafficloc::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                        PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  set_property(GLOBAL APPEND PROPERTY TRAFFICLOC_MODULES ${target})
endfunction()

# Adds every sub-folder of the current source dir that has a CMakeLists.txt, except those named
# in TRAFFICLOC_SKIP_FOLDERS (a developer's way to build part of a tree under construction).
set(TRAFFICLOC_SKIP_FOLDERS "" CACHE STRING "Folder names under src/ and tests/ to leave out")
function(trafficloc_add_subfolders)
  file(GLOB entries LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
  list(SORT entries)
  foreach(entry ${entries})
    get_filename_component(folder ${entry} NAME)
    if(folder IN_LIST TRAFFICLOC_SKIP_FOLDERS)
      continue()
    endif()
    if(IS_DIRECTORY ${entry} AND EXISTS ${entry}/CMakeLists.txt)
      add_subdirectory(${entry})
    endif()
  endforeach()
endfunction()
