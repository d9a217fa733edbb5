occ_test(apps_cli_test SOURCES cli_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(apps_cli_test occbench)
# Hostile inputs through the executable: exit 2 naming the file, no crash.
occ_test(apps_hostile_input_test SOURCES hostile_input_test.cc
         LIBS nlohmann_json::nlohmann_json)
target_include_directories(apps_hostile_input_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(apps_hostile_input_test occbench)
# `cmake --install` into a temporary prefix: the installed executable finds
# its modules relative to itself.
occ_test(apps_install_test SOURCES install_test.cc)
target_include_directories(apps_install_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(apps_install_test PRIVATE
  OCC_CMAKE="${CMAKE_COMMAND}" OCC_BUILD_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(apps_install_test occbench)
