# scenes/: object models (assimp loading), procedural models, layouts, cameras.
add_library(occ_scenes
  mesh.cc
  mesh_loader.cc
  mesh_precheck.cc
  procedural.cc
  bundled_models.cc
  collision.cc
  footprint.cc
  leaf.cc
  variants.cc
  model_library.cc
  mvee_report.cc
  layout.cc
  layout_table.cc
  layout_volume.cc
  trajectory.cc
)
target_include_directories(occ_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_scenes PUBLIC occ_geometry
                      PRIVATE assimp::assimp nlohmann_json::nlohmann_json)
