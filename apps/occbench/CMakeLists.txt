add_executable(occbench main.cc verbs_detect.cc verbs_estimate.cc
  verbs_generate.cc verbs_geometry.cc verbs_merge.cc verbs_perf.cc
  verbs_score.cc verbs_show.cc verbs_sweep.cc verbs_verify.cc)
add_dependencies(occbench occ_version)
target_link_libraries(occbench PRIVATE occ_geometry occ_scenes occ_generator occ_cluster occ_perf occ_detector occ_detector_cnn_loader occ_estimator occ_bench
  CLI11::CLI11 nlohmann_json::nlohmann_json)
# CLI11 (header-only, its implementation compiled into every file that
# includes it: about 12 s each) and nlohmann/json, parsed once for all the
# verb files.
target_precompile_headers(occbench PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp>)
install(TARGETS occbench RUNTIME DESTINATION bin)
