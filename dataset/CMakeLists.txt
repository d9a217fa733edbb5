# dataset/: the files on disk (SPEC section 3): BOP layout and occbench's
# extensions, PNG and PLY writing, COCO export, manifest, atomic writing.
# Depends on geometry/ only (SPEC section 1).
find_package(PNG REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(TBB REQUIRED)
# libdeflate (Debian's libdeflate-dev: pkg-config only, no CMake config):
# whole-buffer deflate and inflate of PNG image data (png_io.cc).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET GLOBAL libdeflate)

add_library(occ_dataset
  atomic_io.cc
  bop_dataset.cc
  bop_scene.cc
  coco.cc
  dataset_writer.cc
  dataset_info.cc
  detections_file.cc
  ellipse_gt.cc
  estimates_file.cc
  json_util.cc
  layout.cc
  manifest.cc
  method_file.cc
  models.cc
  ply_read.cc
  png_io.cc
  png_fast.cc
  image_file.cc
  scene_io.cc
  sha256.cc
  strict_json.cc
  verify.cc
  verify_bop.cc
  verify_coco.cc
)
target_include_directories(occ_dataset PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_dataset
  PUBLIC occ_geometry nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE PNG::PNG PkgConfig::LIBDEFLATE OpenSSL::Crypto TBB::tbb)
# nlohmann/json, parsed once for the whole library.
target_precompile_headers(occ_dataset PRIVATE <nlohmann/json.hpp>)
