# OpenImageIO decodes our PNGs independently of libpng's reading path. As in
# renderer/, through pkg-config: Debian's OpenImageIOConfig.cmake wants
# openimageio-tools installed.
if(NOT TARGET OpenImageIO::OpenImageIO)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OIIO_DATASET_TEST REQUIRED IMPORTED_TARGET OpenImageIO)
  add_library(OpenImageIO::OpenImageIO ALIAS PkgConfig::OIIO_DATASET_TEST)
endif()

occ_test(dataset_files_test
  SOURCES sha256_test.cc atomic_io_test.cc png_test.cc scene_files_test.cc
          manifest_test.cc coco_test.cc models_test.cc dataset_test.cc
          bop_dataset_test.cc
  LIBS occ_dataset OpenImageIO::OpenImageIO)

# A benchmark program, not a test (STYLE: never timed tests).
add_executable(dataset_png_benchmark png_benchmark.cc)
target_link_libraries(dataset_png_benchmark PRIVATE occ_dataset
                      OpenImageIO::OpenImageIO)
target_compile_definitions(dataset_png_benchmark PRIVATE
                           OCC_MODELS_DIR="${OCCBENCH_MODELS_DIR}")

occ_test(dataset_detections_test SOURCES detections_file_test.cc LIBS occ_dataset)

occ_test(dataset_estimates_test SOURCES estimates_file_test.cc LIBS occ_dataset)

# Damages copies of the shared tiny dataset.
occ_test(dataset_verify_test SOURCES verify_test.cc LIBS occ_dataset TINY)

# Hostile JSON and files: nesting, duplicate keys, size limits, long values.
occ_test(dataset_hostile_input_test SOURCES hostile_input_test.cc LIBS occ_dataset)
