// merge: dataset shards into one dataset (SPEC section 4, scale-out issue).
#include <string>

#include "apps/occbench/verbs.h"

namespace occ::app {

void AddMergeVerbs(CLI::App& app, VerbTable& verbs) {
  static std::string out;
  CLI::App* merge = app.add_subcommand("merge", "Merge dataset shards");
  merge->add_option("--out", out, "Merged dataset folder")->required();
  NotYetAvailable(merge, verbs, "scale-out issue");
}

}  // namespace occ::app
