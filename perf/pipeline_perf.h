// The pipeline's perf cases on a real dataset: the duck preset (100 views at
// 640x480, 7 instances per view) generated into a temporary folder, then
// read by the bundled detectors, timed side by side in one run.
// Figures:
//  - pipeline_generate_duck_images_per_s: `generate --preset duck` with 2
//    threads, PNG writing, visibility planning and the manifest included
//    (issue 3 target: >= 10; issue 17: >= 30); pipeline_generate_duck_cpu_s
//    the process CPU time (user + sys) of one such run and
//    pipeline_generate_duck_cpu_per_wall that over its wall time (issue 17:
//    >= 1.7 on 2 idle cores). The same three for cups and duck-train
//    (pipeline_generate_cups_..., pipeline_generate_duck_train_...),
//    interleaved with duck in each round; medians of max(1, repeats / 3)
//    rounds.
//  - pipeline_detect_<method>_instances_per_s for bbox, maskfit and
//    ellipse-unc with 2 threads (ellipse-unc: issue 4 target >= 200), and
//    ..._1_thread for one; RunDetector's own time (masks and depth read
//    from disk included, the scene annotations excluded), median over
//    options.repeats interleaved rounds.
//  - pipeline_annotate_lmo_size_s: `annotate --bop` of a dataset of LM-O's
//    size (1214 images at 640x480, 8 objects per image, generated first and
//    stripped of occbench's files and camera poses) with 2 threads, hard
//    links and the manifest included (issue 15 target: < 10 s).
#pragma once

#include "perf/perf.h"

namespace occ {

// Runs the cases when options.filter is empty or matches "pipeline_..."
// names; returns the number of cases run.
int PipelinePerfCases(const PerfOptions& options, const PerfFigure& figure);

}  // namespace occ
