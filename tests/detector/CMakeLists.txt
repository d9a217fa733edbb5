occ_test(detector_test SOURCES detector_test.cc LIBS occ_detector)
occ_test(detector_cli_test SOURCES detect_cli_test.cc LIBS occ_dataset TINY)

# A benchmark program, not a test (STYLE: never timed tests).
add_executable(detector_benchmark detector_benchmark.cc)
target_link_libraries(detector_benchmark PRIVATE occ_detector)

# ellipse-cnn (libtorch): its own test executables, so that only they pay
# torch's compile time.
occ_test(detector_cnn_unit_test SOURCES cnn_unit_test.cc
         LIBS occ_detector_cnn ${TORCH_LIBRARIES})
target_compile_options(detector_cnn_unit_test PRIVATE ${TORCH_CXX_FLAGS})
occ_test(detector_cnn_cli_test SOURCES cnn_cli_test.cc LIBS occ_bench occ_dataset
         TINY)
target_compile_definitions(detector_cnn_cli_test PRIVATE
  OCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
