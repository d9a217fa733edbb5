// Verbs whose implementation has not landed yet: running one says so with
// exit status 1, while --help already shows the SPEC contract.
#include <iostream>
#include <string>

#include "apps/occbench/verbs.h"

namespace occ::app {

void NotYetAvailable(CLI::App* sub, VerbTable& verbs, const std::string& issue) {
  verbs[sub] = [name = sub->get_name(), issue]() {
    std::cerr << "occbench " << name << ": not yet available (" << issue << ")\n";
    return 1;
  };
}

}  // namespace occ::app
