// occbench: one executable, `occbench VERB [options]` (SPEC section 4).
// Exit status: 0 done, 2 bad input or usage, 1 any other failure.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "apps/occbench/verbs.h"
#include "dataset/json_util.h"
#include "occbench/version.h"
#include "geometry/error.h"

namespace {

// Verbs write their paths and command lines into JSON files (result files'
// `command` and `params`, `mvee --json`, models, sweeps), and JSON holds
// UTF-8 text: an argument that is not UTF-8 is refused up front, naming it
// (README, Input limits), rather than failing once the work is done.
void CheckUtf8Arguments(const CLI::App& sub) {
  for (const CLI::Option* opt : sub.get_options()) {
    for (const std::string& v : opt->results()) {
      if (occ::IsUtf8(v)) continue;
      std::string shown;
      for (unsigned char c : occ::ShortValue(v)) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02x", c);
        shown += c >= 0x20 && c < 0x7f ? std::string(1, char(c)) : hex;
      }
      throw occ::BadInput("", opt->get_name(),
                          "not valid UTF-8 (\"" + shown +
                              "\"); occbench writes its arguments into JSON "
                              "files, which hold UTF-8 text");
    }
  }
}

}  // namespace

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
      if (it == verbs.end()) continue;
      CheckUtf8Arguments(*sub);
      return it->second();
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
