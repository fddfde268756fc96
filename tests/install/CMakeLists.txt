# The installed edge runtime: `cmake --install` into a temporary prefix, its library free of
# PCL and Embree, a tiny program outside the tree built against it (find_package and
# pkg-config) and the installed trafficloc-localize, each localizing one generated image.
add_test(NAME install.consumer_localizes_from_the_installed_tree
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work
          ${CMAKE_CURRENT_SOURCE_DIR}/consumer $<TARGET_FILE:trafficloc> ${PROJECT_BINARY_DIR}/tests/cli/small_dataset/old_town_02)
set_tests_properties(install.consumer_localizes_from_the_installed_tree PROPERTIES
  FIXTURES_REQUIRED small_dataset LABELS install TIMEOUT 600 PASS_REGULAR_EXPRESSION "\nok\n?$")
