# generator/: datasets from configs: visibility-controlled sampling, writing
# views, COCO export, shards and their merge, sharded runs on Slurm.
find_package(TBB REQUIRED)
add_library(occ_generator
  config.cc
  presets.cc
  annotate.cc
  streams.cc
  plan_models.cc
  plan_draws.cc
  occluders.cc
  plan_static.cc
  plan_per_view.cc
  scene_plan.cc
  progress.cc
  generator.cc
  shard.cc
  merge.cc
  bop_source.cc
  bop_frames.cc
  bop_image.cc
  bop_annotate.cc
  slurm_generate.cc
)
target_include_directories(occ_generator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_generator PUBLIC occ_renderer occ_scenes occ_dataset occ_cluster
  nlohmann_json::nlohmann_json PRIVATE TBB::tbb)
add_dependencies(occ_generator occ_version)
# nlohmann/json, parsed once for the whole library.
target_precompile_headers(occ_generator PRIVATE <nlohmann/json.hpp>)
