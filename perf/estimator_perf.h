// The estimators' perf cases (issue 5 targets: evar-kl for one object seen
// in 100 views <= 5 ms; a cups-sized scene, 19 objects in 60 views, <= 1 s
// on 2 cores). Synthetic noisy tracks made here: a known ellipsoid seen by
// cameras on a ring, exact projected ellipses, Q from a partly shrunk box,
// offsets with Gaussian noise of the reported sigmas and sigma_obs the RMS
// divergence under that noise (as the oracle-noise detector reports it).
// Figures, each the median over interleaved rounds (options.repeats rounds,
// every method in turn in each, the median of 5 calls per method and round; the scene
// with 2 threads and 1 in turn, repeats / 2 rounds): estimator_<method>_100_views_ms
// for the four methods, estimator_evar_kl_scene_2_threads_ms and
// estimator_evar_kl_scene_1_thread_ms, estimator_evar_kl_100_views_o3d (the
// O3D reached, a sanity check). Issue 17's targets: evar-kl <= 1 ms, e-var
// <= 0.7 ms.
#pragma once

#include "perf/perf.h"

namespace occ {

// Runs the cases when options.filter is empty or names them ("estimator");
// returns the number of cases run.
int EstimatorPerfCases(const PerfOptions& options, const PerfFigure& figure);

}  // namespace occ
