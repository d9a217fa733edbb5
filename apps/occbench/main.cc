// occbench: one executable, `occbench VERB [options]` (SPEC section 4).
// Exit status: 0 done, 2 bad input or usage, 1 any other failure.
#include <CLI/CLI.hpp>
#include <iostream>

#include "apps/occbench/verbs.h"
#include "occbench/version.h"
#include "geometry/error.h"

int main(int argc, char** argv) {
  CLI::App app{
      "occbench: occluded objects as ellipses and ellipsoids - synthetic "
      "datasets with exact ground truth, bundled detectors and estimators, "
      "reproducible scoring."};
  app.set_version_flag("--version", std::string(OCCBENCH_VERSION));
  app.require_subcommand(1);
  app.fallthrough(false);
  occ::app::VerbTable verbs;
  occ::app::AddGeometryVerbs(app, verbs);
  occ::app::AddGenerateVerbs(app, verbs);
  occ::app::AddDetectVerbs(app, verbs);
  occ::app::AddEstimateVerbs(app, verbs);
  occ::app::AddSweepVerbs(app, verbs);
  occ::app::AddShowVerbs(app, verbs);
  occ::app::AddMergeVerbs(app, verbs);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    for (const CLI::App* sub : app.get_subcommands()) {
      auto it = verbs.find(sub);
      if (it != verbs.end()) return it->second();
    }
    std::cerr << "occbench: no verb given (see occbench --help)\n";
    return 2;
  } catch (const occ::Error& e) {
    std::cerr << "occbench: error: " << e.what() << "\n";
    return e.kind() == occ::Error::Kind::kBadInput ? 2 : 1;
  } catch (const std::exception& e) {
    std::cerr << "occbench: failure: " << e.what() << "\n";
    return 1;
  }
}
