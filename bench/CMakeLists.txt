# bench/: scoring (2D and 3D), sweeps, results (SPEC section 1): depends on
# dataset/ and geometry/ (and cluster/, the Slurm launcher, for sweeps).
add_library(occ_bench
  calibration.cc
  overlay.cc
  result_file.cc
  score2d.cc
  score2d_report.cc
  score3d.cc
  score3d_report.cc
  process.cc
  sweep.cc
  sweep_config.cc
  sweep_bundled.cc
  sweep_slurm.cc
  leaderboard.cc
  leaderboard_html.cc
)
target_include_directories(occ_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_bench PUBLIC occ_dataset occ_geometry occ_cluster)
add_dependencies(occ_bench occ_version)
# Overlay pictures (overlay.cc): drawing only.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_include_directories(occ_bench PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(occ_bench PRIVATE ${OpenCV_LIBS})
# nlohmann/json, parsed once for the whole library.
target_precompile_headers(occ_bench PRIVATE <nlohmann/json.hpp>)
