find_package(TBB REQUIRED)
occ_test(estimator_test
  SOURCES estimator_test.cc view_selection_test.cc divergence_test.cc
          associate_test.cc jacobian_test.cc
  LIBS occ_estimator occ_scenes TBB::tbb)
target_include_directories(estimator_test PRIVATE ${PROJECT_SOURCE_DIR})

# A benchmark program, not a test (STYLE: never timed tests).
find_package(benchmark REQUIRED)
add_executable(estimator_benchmark estimator_benchmark.cc)
target_include_directories(estimator_benchmark PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(estimator_benchmark PRIVATE occ_estimator occ_scenes TBB::tbb
                      benchmark::benchmark)

# A diagnostic program, not a test: evar-kl against e-var on a dataset.
add_executable(estimator_diagnose estimator_diagnose.cc)
target_include_directories(estimator_diagnose PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(estimator_diagnose PRIVATE occ_estimator TBB::tbb)

# The verbs as a user runs them, on the shared tiny dataset.
occ_test(estimator_cli_test SOURCES estimate_cli_test.cc associate_cli_test.cc
  LIBS nlohmann_json::nlohmann_json TINY)

# Estimator time against views and objects (issue 17, point 4; perf/scaling.sh
# runs it), on the synthetic tracks of synthetic.h. Not in ctest.
add_executable(estimator_scaling_benchmark estimator_scaling_benchmark.cc)
target_include_directories(estimator_scaling_benchmark PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(estimator_scaling_benchmark PRIVATE occ_estimator occ_scenes TBB::tbb)
