occ_test(bench_score3d_test SOURCES score3d_test.cc LIBS occ_bench)
target_include_directories(bench_score3d_test PRIVATE ${PROJECT_SOURCE_DIR})
occ_test(bench_score2d_test SOURCES score2d_test.cc calibration_result_test.cc
         score2d_category_test.cc LIBS occ_bench)
# score on category detections, as a user runs it (needs occbench).
occ_test(bench_score_category_cli_test SOURCES score_category_cli_test.cc
         LIBS nlohmann_json::nlohmann_json)
target_include_directories(bench_score_category_cli_test PRIVATE
                           ${PROJECT_SOURCE_DIR})
add_dependencies(bench_score_category_cli_test occbench)
# Sweeps and the leaderboard drive the occbench executable (and Chromium).
occ_test(bench_sweep_test SOURCES sweep_test.cc leaderboard_test.cc
         sweep_associate_test.cc LIBS occ_bench)
target_include_directories(bench_sweep_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(bench_sweep_test occbench)
# Draws on the shared tiny dataset.
occ_test(bench_overlay_test SOURCES overlay_test.cc LIBS occ_bench TINY)
