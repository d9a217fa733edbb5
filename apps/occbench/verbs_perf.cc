// perf (the perf harness, perf/perf.h): argument parsing and dispatch only.
#include <iostream>

#include "apps/occbench/verbs.h"
#include "perf/perf.h"
#include "scenes/bundled_models.h"

namespace occ::app {

void AddPerfVerbs(CLI::App& app, VerbTable& verbs) {
  static PerfOptions perf{DefaultModelsDir(), "", 7};
  CLI::App* p = app.add_subcommand("perf", "Perf harness: one figure per line, 'name: value unit'");
  p->add_option("--filter", perf.filter, "Run only cases whose name contains this");
  p->add_option("--repeats", perf.repeats, "Timed runs per case (median)")
      ->check(CLI::Range(1, 1000));
  p->add_option("--models-dir", perf.models_dir, "assimp-testmodels folder");
  verbs[p] = [] {
    RunPerf(perf, std::cout);
    return 0;
  };
}

}  // namespace occ::app
