# Issue 14's hostile replay: every case of cases.sh (configs, sweep configs,
# method and result files, datasets, meshes, faults) through the executable,
# checked for crashes, hangs, the exit status, the message and leftovers.
add_test(NAME hostile_replay
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay.sh $<TARGET_FILE:occbench>
                 ${OCCBENCH_MODELS_DIR})
set_tests_properties(hostile_replay PROPERTIES TIMEOUT 1500 PROCESSORS 2 ENVIRONMENT JOBS=2)
