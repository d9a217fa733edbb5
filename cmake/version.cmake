# Run at every build (target occ_version): writes generated/occbench/version.h
# from `git describe`, touching it only when the version changed, so that
# every output file names the code that made it, not the code of the last
# configure. Inputs: SOURCE_DIR, OUTPUT, PROJECT_VERSION.
execute_process(COMMAND git describe --always --dirty --abbrev=12
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE OCCBENCH_GIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT OCCBENCH_GIT)
  set(OCCBENCH_GIT "unknown")
endif()
set(OCCBENCH_VERSION_STRING "${PROJECT_VERSION}+${OCCBENCH_GIT}")
configure_file(${SOURCE_DIR}/cmake/version.h.in ${OUTPUT}.tmp @ONLY)
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUTPUT}.tmp ${OUTPUT})
file(REMOVE ${OUTPUT}.tmp)
