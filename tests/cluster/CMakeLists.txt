# tests/cluster/: the Slurm launcher. launcher_script_test needs no cluster;
# slurm_cluster_test starts a one-node Slurm cluster per test with
# slurm_cluster.sh (root, slurm-wlm and munge; skipped otherwise), one test
# at a time.
occ_test(cluster_launcher_script_test SOURCES launcher_script_test.cc LIBS occ_cluster)
add_dependencies(cluster_launcher_script_test occbench)

add_executable(cluster_slurm_test slurm_cluster_test.cc)
target_link_libraries(cluster_slurm_test PRIVATE occ_cluster nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(cluster_slurm_test PRIVATE
  OCC_BINARY="$<TARGET_FILE:occbench>"
  OCC_SLURM_CLUSTER_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh")
add_dependencies(cluster_slurm_test occbench)
gtest_discover_tests(cluster_slurm_test DISCOVERY_TIMEOUT 60
  PROPERTIES RESOURCE_LOCK slurm_cluster TIMEOUT 600)
