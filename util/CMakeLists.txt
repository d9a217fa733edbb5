find_package(TBB REQUIRED)
# util/: what every module uses and that is not geometry: the one error type
# (error.h), seeded random streams (random.h), run-time modules loaded with
# dlopen (module.h) and the thread policy (threads.h). Below geometry;
# depends on nothing of occbench's.
add_library(occ_util module.cc threads.cc)
target_include_directories(occ_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_util PUBLIC TBB::tbb PRIVATE ${CMAKE_DL_LIBS})
