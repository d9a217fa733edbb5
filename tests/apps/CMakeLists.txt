occ_test(apps_cli_test SOURCES cli_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(apps_cli_test occbench)
