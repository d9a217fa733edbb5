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
  train_detector.cc
  unc_model.cc
)
target_include_directories(occ_detector PUBLIC ${PROJECT_SOURCE_DIR}
                           PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(occ_detector PUBLIC occ_dataset occ_geometry
                      PRIVATE TBB::tbb)

# detector/cnn/: the learned detector, ellipse-cnn (libtorch, CPU). Only
# these files include torch, so only they pay its compile time. The bundled
# model is compiled in (cnn_default_model.cc, .incbin).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
set(OCC_CNN_MODEL ${CMAKE_CURRENT_SOURCE_DIR}/models/ellipse_cnn_default.pt)
add_library(occ_detector_cnn
  cnn/cnn_calibrate.cc
  cnn/cnn_data.cc
  cnn/cnn_default_model.cc
  cnn/cnn_detect.cc
  cnn/cnn_loss.cc
  cnn/cnn_net.cc
  cnn/cnn_train.cc
)
target_include_directories(occ_detector_cnn PUBLIC ${PROJECT_SOURCE_DIR}
                           PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(occ_detector_cnn PRIVATE ${TORCH_CXX_FLAGS})
# torch/torch.h is most of each file's compile time: parse it once.
target_precompile_headers(occ_detector_cnn PRIVATE <torch/torch.h>)
# torch stays PRIVATE: cnn_detect.h and cnn_train.h, what apps/ includes, are
# torch-free.
target_link_libraries(occ_detector_cnn PUBLIC occ_dataset occ_geometry
                      PRIVATE ${TORCH_LIBRARIES} TBB::tbb ${OpenCV_LIBS})

# The executable does not link occ_detector_cnn: libtorch's static
# initialisation costs every process that links it about 0.8 s, so the torch
# code is the module libocc_cnn.so, loaded with dlopen only when ellipse-cnn
# runs (cnn/cnn_api.h). Its copies of the static libraries stay private
# (--exclude-libs): the module exports only occ_cnn_api.
add_library(occ_cnn MODULE cnn/cnn_module.cc)
target_link_libraries(occ_cnn PRIVATE occ_detector_cnn)
target_link_options(occ_cnn PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
install(TARGETS occ_cnn LIBRARY DESTINATION lib/occbench)
# What the executable and the perf harness link instead: torch-free
# forwarding functions that load the module on first use.
add_library(occ_detector_cnn_loader cnn/cnn_loader.cc)
target_include_directories(occ_detector_cnn_loader PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_detector_cnn_loader PUBLIC occ_dataset occ_geometry
                      PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(occ_detector_cnn_loader occ_cnn)
set_source_files_properties(cnn/cnn_loader.cc PROPERTIES COMPILE_DEFINITIONS
  "OCC_CNN_MODULE=\"$<TARGET_FILE:occ_cnn>\";OCC_CNN_MODULE_FILE=\"$<TARGET_FILE_NAME:occ_cnn>\"")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/models)
if(EXISTS ${OCC_CNN_MODEL})
  set_source_files_properties(cnn/cnn_default_model.cc PROPERTIES
    COMPILE_DEFINITIONS "OCC_CNN_DEFAULT_MODEL=\"${OCC_CNN_MODEL}\""
    OBJECT_DEPENDS ${OCC_CNN_MODEL})
endif()
