occ_test(util_layering_test SOURCES layering_test.cc)
target_compile_definitions(util_layering_test PRIVATE OCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
