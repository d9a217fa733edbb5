occ_test(detector_test SOURCES detector_test.cc LIBS occ_detector)
occ_test(detector_cli_test SOURCES detect_cli_test.cc LIBS occ_dataset)
add_dependencies(detector_cli_test occbench)
