# scenes/: object models (assimp loading), procedural models, layouts, cameras.
add_library(occ_scenes
  mesh.cc
  mesh_loader.cc
  procedural.cc
  bundled_models.cc
)
target_include_directories(occ_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_scenes PUBLIC occ_geometry PRIVATE assimp::assimp)
