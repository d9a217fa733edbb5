occ_test(apps_cli_test SOURCES cli_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(apps_cli_test occbench)
# Hostile inputs through the executable: exit 2 naming the file, no crash;
# the datasets read are the shared tiny one and copies of it.
occ_test(apps_hostile_input_test SOURCES hostile_input_test.cc
         LIBS nlohmann_json::nlohmann_json TINY)
# `cmake --install` into a temporary prefix: the installed executable finds
# its modules relative to itself.
occ_test(apps_install_test SOURCES install_test.cc)
target_compile_definitions(apps_install_test PRIVATE
  OCC_CMAKE="${CMAKE_COMMAND}" OCC_BUILD_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(apps_install_test occbench)
