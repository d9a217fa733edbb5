// verify (dataset check, dataset/verify.h), SPEC section 4: argument parsing
// and dispatch only.
#include <iostream>
#include <string>

#include "apps/occbench/verbs.h"
#include "dataset/verify.h"

namespace occ::app {
namespace {

int RunVerify(const std::string& data, int threads) {
  const VerifyReport r = VerifyDataset(data, threads);
  if (r.ok()) {
    std::cout << data << ": " << r.Summary();
    return 0;
  }
  std::cerr << data << ": dataset check failed:\n" << r.Summary(20);
  return 2;
}

}  // namespace

void AddVerifyVerbs(CLI::App& app, VerbTable& verbs) {
  static std::string vdata;
  static int vthreads = 0;
  CLI::App* verify =
      app.add_subcommand("verify",
                         "Check a dataset: manifest, JSON formats (SPEC section 3), masks "
                         "against the counts and boxes; exit 2 listing what is wrong");
  verify->add_option("--data", vdata, "Dataset folder")->required();
  verify->add_option("--threads", vthreads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  verbs[verify] = [] { return RunVerify(vdata, vthreads); };
}

}  // namespace occ::app
