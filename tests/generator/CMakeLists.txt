occ_test(generator_dataset_test SOURCES generated_dataset_test.cc categories_test.cc
         LIBS occ_generator)
occ_test(generator_cli_test SOURCES generate_cli_test.cc LIBS occ_generator)
add_dependencies(generator_cli_test occbench)
occ_test(generator_shard_merge_test SOURCES shard_merge_test.cc)
target_include_directories(generator_shard_merge_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(generator_shard_merge_test occbench)
occ_test(generator_train_presets_test SOURCES train_presets_test.cc LIBS occ_generator)
occ_test(generator_hostile_input_test SOURCES hostile_input_test.cc LIBS occ_generator)
add_dependencies(generator_hostile_input_test occbench)
find_package(JPEG REQUIRED)
# BOP datasets made from copies of the shared tiny dataset.
occ_test(generator_annotate_bop_test SOURCES annotate_bop_test.cc
         LIBS occ_generator JPEG::JPEG TINY)
occ_test(generator_streams_test SOURCES streams_test.cc LIBS occ_generator)
occ_test(generator_options_test SOURCES generate_options_test.cc)
add_dependencies(generator_options_test occbench)
# One pipeline over every scene's views: same bytes with 1, 2 and 3 threads.
occ_test(generator_pipeline_test SOURCES pipeline_test.cc LIBS occ_generator)
