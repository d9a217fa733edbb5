occ_test(apps_cli_test SOURCES cli_test.cc LIBS occ_geometry)
add_dependencies(apps_cli_test occbench)
