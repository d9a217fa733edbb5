cmake_minimum_required(VERSION 3.18)
project(occbench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-Wall -Wextra)

# Every dependency comes from Debian 12 packages (see Makefile: APT_PACKAGES).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
# libtorch (Debian's libtorch-dev, CPU): detector/cnn/ and its tests only.
find_package(Torch REQUIRED)

# One version string for the code, carried into every output file: written
# at every build (not only at configure) by cmake/version.cmake.
set(OCCBENCH_VERSION_HEADER ${PROJECT_BINARY_DIR}/generated/occbench/version.h)
add_custom_target(occ_version ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUTPUT=${OCCBENCH_VERSION_HEADER} -DPROJECT_VERSION=${PROJECT_VERSION}
          -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${OCCBENCH_VERSION_HEADER}
  COMMENT "occbench version")
include_directories(${PROJECT_BINARY_DIR}/generated)

enable_testing()
include(GoogleTest)

# Layering (SPEC section 1): geometry <- scenes <- renderer <- generator;
# dataset <- detector/estimator/bench; apps and perf link everything.
add_subdirectory(util)
add_subdirectory(geometry)
add_subdirectory(scenes)
add_subdirectory(dataset)
add_subdirectory(cluster)
add_subdirectory(detector)
add_subdirectory(bench)
add_subdirectory(estimator)
add_subdirectory(renderer)
add_subdirectory(generator)
add_subdirectory(perf)
add_subdirectory(apps/occbench)
add_subdirectory(tests)
# Fuzz targets: replay smoke tests here, libFuzzer with OCC_FUZZ=ON (TESTING.md).
add_subdirectory(fuzz)
