# cluster/: a generic Slurm array-job launcher (sbatch script, submission,
# squeue polling, per-task exit markers). Depends on util/error.h and
# dataset/atomic_io only, so any verb can run its work as an array job.
add_library(occ_cluster slurm.cc)
target_include_directories(occ_cluster PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_cluster PUBLIC occ_dataset)
