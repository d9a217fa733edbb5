# estimator/: the bundled multi-view ellipsoid estimators (SPEC section 1):
# depends on dataset/ and geometry/ only. Ceres stays inside refine.cc.
find_package(Ceres REQUIRED)
find_package(TBB REQUIRED)

add_library(occ_estimator
  associate.cc
  estimator.cc
  linear_solvers.cc
  refine.cc
  run_estimator.cc
  tracks.cc
  view_selection.cc
)
target_include_directories(occ_estimator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_estimator
  PUBLIC occ_geometry occ_dataset Eigen3::Eigen
  PRIVATE Ceres::ceres TBB::tbb)
