occ_test(generator_dataset_test SOURCES generated_dataset_test.cc categories_test.cc
         LIBS occ_generator)
occ_test(generator_cli_test SOURCES generate_cli_test.cc LIBS occ_generator)
add_dependencies(generator_cli_test occbench)
occ_test(generator_shard_merge_test SOURCES shard_merge_test.cc)
target_include_directories(generator_shard_merge_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(generator_shard_merge_test occbench)
occ_test(generator_train_presets_test SOURCES train_presets_test.cc LIBS occ_generator)
