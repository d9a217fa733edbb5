# util/: what every module uses and that is not geometry: the one error type
# (error.h), seeded random streams (random.h) and run-time modules loaded with
# dlopen (module.h). Below geometry; depends on nothing of occbench's.
add_library(occ_util module.cc)
target_include_directories(occ_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_util PRIVATE ${CMAKE_DL_LIBS})
