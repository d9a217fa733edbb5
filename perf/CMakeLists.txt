# perf/: the perf harness behind `occbench perf`. It times every module, so
# like apps/ it may link all of them. CGAL's reference MVEE lives in
# cgal_reference.cc alone.
add_library(occ_perf
  perf.cc
  cgal_reference.cc
  renderer_perf.cc
  estimator_perf.cc
  pipeline_perf.cc
)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
target_include_directories(occ_perf PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_perf PUBLIC occ_geometry occ_scenes occ_renderer
  PRIVATE occ_estimator occ_generator occ_detector occ_detector_cnn_loader CGAL::CGAL embree TBB::tbb)

# MVEE time against vertex count (issue 17, point 4; perf/scaling.sh runs it). Not in ctest.
add_executable(mvee_scaling_benchmark mvee_scaling_benchmark.cc)
target_link_libraries(mvee_scaling_benchmark PRIVATE occ_geometry)
