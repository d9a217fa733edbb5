// The one tiny dataset (`occbench generate --preset tiny`) that the suites
// reading a generated dataset share, instead of each test process
// generating its own.
//
// Why a ctest fixture in the build tree, not a cached generation inside the
// test process: ctest runs every test in a process of its own, so a
// function-static cache (or SetUpTestSuite) still generates once per test.
// The fixture test tiny_dataset (FIXTURES_SETUP, tests/CMakeLists.txt)
// generates it once per ctest run, before the tests that require it, and
// `ctest -R PATTERN` pulls it in for any of them. It regenerates on every
// run, so the dataset is always that of the occbench just built, and
// replaces the folder only when the bytes changed (tiny_dataset.sh), so
// tests of another ctest run reading it are undisturbed. The fixture's
// cleanup, tiny_dataset_unchanged, runs `occbench verify` on it after them:
// a test that wrote into it fails there.
//
// Read-only for the tests: a test that changes a dataset changes a copy in
// its own TempFolder (VerifyTiny, HostileInput). The suites that use it are
// declared with occ_test(... TINY), which passes its path and the script.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/common/cli.h"

namespace occ::test {

#if defined(OCC_TINY_DATASET) && defined(OCC_TINY_DATASET_SCRIPT)
// The dataset's folder. A test executable run by hand, outside ctest,
// generates it here when it is missing.
inline std::filesystem::path TinyDataset() {
  const std::filesystem::path dir = OCC_TINY_DATASET;
  if (!std::filesystem::exists(dir)) {
    const RunResult r = Shell("sh " + Quote(OCC_TINY_DATASET_SCRIPT) + " " + Quote(OCC_BINARY) +
                              " " + Quote(dir.string()));
    EXPECT_EQ(r.status, 0) << r.out;
  }
  return dir;
}
#endif

}  // namespace occ::test
