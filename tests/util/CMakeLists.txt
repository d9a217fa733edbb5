occ_test(util_layering_test SOURCES layering_test.cc)
target_compile_definitions(util_layering_test PRIVATE OCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Every C++ file as .clang-format says (issue 16, point 8).
add_test(NAME format_check
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${PROJECT_SOURCE_DIR})

occ_test(util_threads_test SOURCES threads_test.cc LIBS occ_util)
