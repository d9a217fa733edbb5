# One GoogleTest executable per module folder; ctest runs them all.
set(OCCBENCH_MODELS_DIR "/usr/share/assimp/models")

function(occ_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    OCC_MODELS_DIR="${OCCBENCH_MODELS_DIR}"
    OCC_BINARY="$<TARGET_FILE:occbench>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(geometry)
add_subdirectory(scenes)
add_subdirectory(dataset)
add_subdirectory(detector)
add_subdirectory(bench)
add_subdirectory(estimator)
add_subdirectory(renderer)
add_subdirectory(apps)
add_subdirectory(generator)
add_subdirectory(cluster)
add_subdirectory(hostile)
