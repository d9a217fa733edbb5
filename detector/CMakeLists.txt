# detector/: the bundled 2D detectors writing detection files (SPEC section
# 1): depends on dataset/ and geometry/ only. The default ellipse-unc model is
# compiled in from models/ellipse_unc_default.json.
find_package(TBB REQUIRED)

set(OCC_DEFAULT_MODEL ${CMAKE_CURRENT_SOURCE_DIR}/models/ellipse_unc_default.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${OCC_DEFAULT_MODEL})
file(READ ${OCC_DEFAULT_MODEL} OCC_DEFAULT_MODEL_JSON)
configure_file(default_model.h.in
               ${PROJECT_BINARY_DIR}/generated/detector/default_model.h @ONLY)

add_library(occ_detector
  detect.cc
  ellipse_fit.cc
  image_input.cc
  lbfgs.cc
  methods.cc
  oracle.cc
  silhouette.cc
  unc_model.cc
)
target_include_directories(occ_detector PUBLIC ${PROJECT_SOURCE_DIR}
                           PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(occ_detector PUBLIC occ_dataset occ_geometry
                      PRIVATE TBB::tbb)
