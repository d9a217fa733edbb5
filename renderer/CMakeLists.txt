# renderer/: the Embree 3 scene and the passes of a view (RGB, depth, visible
# labels, amodal masks). OpenImageIO (textures, backgrounds) stays inside
# the image_oiio module; Embree and TBB inside the passes.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
# Debian's OpenImageIOConfig.cmake stops CMake unless openimageio-tools is
# installed (it checks /usr/bin/iconvert), so OpenImageIO comes through
# pkg-config, under the name its config would give it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET GLOBAL OpenImageIO)
if(NOT TARGET OpenImageIO::OpenImageIO)
  add_library(OpenImageIO::OpenImageIO ALIAS PkgConfig::OIIO)
endif()

add_library(occ_renderer
  renderer.cc
  rays.cc
  visible_pass.cc
  shade.cc
  amodal_pass.cc
  background.cc
  image.cc
  tga.cc
)
target_include_directories(occ_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_renderer
  PUBLIC occ_geometry occ_scenes
  PRIVATE embree TBB::tbb ${CMAKE_DL_LIBS})

# OpenImageIO is loaded on demand (see image_oiio.h): a module of its own,
# found relative to the executable (installed: PREFIX/lib/occbench/), else
# at its build path (util/module.h).
add_library(occ_image_oiio MODULE image_oiio.cc)
target_include_directories(occ_image_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_image_oiio PRIVATE OpenImageIO::OpenImageIO)
add_dependencies(occ_renderer occ_image_oiio)
set_source_files_properties(image.cc PROPERTIES COMPILE_DEFINITIONS
  "OCC_IMAGE_OIIO_MODULE=\"$<TARGET_FILE:occ_image_oiio>\";OCC_IMAGE_OIIO_FILE=\"$<TARGET_FILE_NAME:occ_image_oiio>\"")
install(TARGETS occ_image_oiio LIBRARY DESTINATION lib/occbench)
