// occbench: one executable, `occbench VERB [options]` (SPEC section 4).
// Exit status: 0 done, 2 bad input or usage, 1 any other failure.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

#include "apps/occbench/verbs.h"
#include "dataset/json_util.h"
#include "occbench/version.h"
#include "util/error.h"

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

// Every verb writes --out as a staging file or folder beside it, renamed
// when whole, and the folders leading to it are made: the nearest folder
// of that path that exists must take new entries. One that cannot (a
// read-only file system or bind mount, an immutable folder, permission
// bits for a user other than root) is refused before any work, naming it,
// instead of failing with exit 1 once the work is done. An existing --out
// folder is written into (sweep, leaderboard) and is checked too.
void CheckOutputFolder(const CLI::App& sub) {
  namespace fs = std::filesystem;
  const CLI::Option* opt = sub.get_option_no_throw("--out");
  if (opt == nullptr || opt->results().empty()) return;
  const fs::path out(opt->results().front());
  std::error_code ec;
  std::vector<fs::path> folders;
  if (fs::is_directory(out, ec)) folders.push_back(out);
  fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  while (!fs::exists(dir, ec) && dir.has_relative_path() && dir != dir.parent_path()) {
    dir = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
  }
  if (fs::is_directory(dir, ec)) folders.push_back(dir);
  for (const fs::path& f : folders) {
    if (::access(f.c_str(), W_OK | X_OK) == 0) continue;
    const int err = errno;
    throw occ::BadInput(f.string(), "--out",
                        std::string("the output folder cannot be written (") + std::strerror(err) +
                            "); nothing was done");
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
  // In the order of `occbench --help`.
  occ::app::AddGeometryVerbs(app, verbs);
  occ::app::AddPerfVerbs(app, verbs);
  occ::app::AddGenerateVerbs(app, verbs);
  occ::app::AddDetectVerbs(app, verbs);
  occ::app::AddScoreVerbs(app, verbs);
  occ::app::AddEstimateVerbs(app, verbs);
  occ::app::AddSweepVerbs(app, verbs);
  occ::app::AddShowVerbs(app, verbs);
  occ::app::AddVerifyVerbs(app, verbs);
  occ::app::AddMergeVerbs(app, verbs);
  // CLI11 reports a mistyped verb as "A subcommand is required", naming
  // nothing: name it.
  if (argc >= 2 && argv[1][0] != '-') {
    try {
      app.get_subcommand(argv[1]);
    } catch (const CLI::OptionNotFound&) {
      std::cerr << "occbench: error: unknown verb '" << occ::ShortValue(argv[1])
                << "' (see occbench --help)\n";
      return 2;
    }
  }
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
      CheckOutputFolder(*sub);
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
