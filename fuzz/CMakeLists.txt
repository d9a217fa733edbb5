# Fuzz targets (TESTING.md): one LLVMFuzzerTestOneInput per file, seed
# corpora in corpus/<target>/.
#
# OCC_FUZZ=ON (`make fuzz`: clang, build-fuzz/): linked with libFuzzer
# (-fsanitize=fuzzer; the whole tree is compiled with
# -fsanitize=fuzzer-no-link,address,undefined by the Makefile).
# OCC_FUZZ=OFF (the normal build): linked with replay_main.cc, which runs
# every corpus file through the target once; ctest runs that as a smoke
# test (fuzz_smoke.<target>), so `make test` covers every target.
option(OCC_FUZZ "Link the fuzz targets with libFuzzer (clang)" OFF)
if(NOT OCC_FUZZ)
  add_library(occ_fuzz_replay STATIC replay_main.cc)
else()
  # clang 14 refuses lambdas that capture structured bindings (allowed from
  # C++20, implemented in clang 16), which these files do. No fuzz target
  # links their code (dataset verification), so the fuzz build leaves them
  # out of their library rather than change the module for clang 14.
  # (bench/score2d.cc no longer captures one: fuzz_results links it, for
  # the sweep config's VisibilityBinWidthProblem.)
  function(occ_fuzz_skip target)
    get_target_property(_srcs ${target} SOURCES)
    list(REMOVE_ITEM _srcs ${ARGN})
    set_property(TARGET ${target} PROPERTY SOURCES ${_srcs})
  endfunction()
  occ_fuzz_skip(occ_dataset verify.cc verify_bop.cc verify_coco.cc)
endif()

function(occ_fuzz_target name)
  add_executable(${name} ${name}.cc)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN})
  if(OCC_FUZZ)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_link_libraries(${name} PRIVATE occ_fuzz_replay)
    add_test(NAME fuzz_smoke.${name}
             COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
endfunction()

occ_fuzz_target(fuzz_json occ_dataset)
occ_fuzz_target(fuzz_detections occ_dataset)
occ_fuzz_target(fuzz_estimates occ_dataset)
occ_fuzz_target(fuzz_png occ_dataset)
occ_fuzz_target(fuzz_config occ_generator occ_dataset)
occ_fuzz_target(fuzz_results occ_bench occ_dataset)
occ_fuzz_target(fuzz_mesh occ_scenes)
occ_fuzz_target(fuzz_tga occ_renderer)

add_custom_target(occ_fuzz_targets DEPENDS fuzz_json fuzz_detections
  fuzz_estimates fuzz_png fuzz_config fuzz_results fuzz_mesh fuzz_tga)
