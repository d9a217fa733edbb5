# One GoogleTest executable per module folder; ctest runs them all.
set(OCCBENCH_MODELS_DIR "/usr/share/assimp/models")

# The tiny dataset that the suites declared TINY read (tests/common/
# tiny_dataset.h says why a fixture): generated once per ctest run before
# them, checked unchanged by `occbench verify` after them.
set(OCC_TINY_DATASET "${CMAKE_CURRENT_BINARY_DIR}/fixtures/tiny")
set(OCC_TINY_DATASET_SCRIPT "${CMAKE_CURRENT_SOURCE_DIR}/common/tiny_dataset.sh")
add_test(NAME tiny_dataset
         COMMAND sh ${OCC_TINY_DATASET_SCRIPT} $<TARGET_FILE:occbench> ${OCC_TINY_DATASET})
add_test(NAME tiny_dataset_unchanged
         COMMAND $<TARGET_FILE:occbench> verify --data ${OCC_TINY_DATASET})
set_tests_properties(tiny_dataset PROPERTIES FIXTURES_SETUP tiny_dataset)
set_tests_properties(tiny_dataset_unchanged PROPERTIES FIXTURES_CLEANUP tiny_dataset)

# occ_test(NAME SOURCES ... [LIBS ...] [TINY]): one GoogleTest executable,
# its tests discovered for ctest; TINY: they read the shared tiny dataset.
function(occ_test name)
  cmake_parse_arguments(T "TINY" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    OCC_MODELS_DIR="${OCCBENCH_MODELS_DIR}"
    OCC_BINARY="$<TARGET_FILE:occbench>")
  if(T_TINY)
    target_compile_definitions(${name} PRIVATE
      OCC_TINY_DATASET="${OCC_TINY_DATASET}"
      OCC_TINY_DATASET_SCRIPT="${OCC_TINY_DATASET_SCRIPT}")
    add_dependencies(${name} occbench)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES FIXTURES_REQUIRED tiny_dataset)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(util)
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
