// The base of a GoogleTest suite whose tests share one temporary folder
// (temp_folder.h's TempFolder): the suite's SetUpTestSuite calls
// MakeSuiteFolder(prefix) before writing into it; the folder and what it
// holds go after the suite's last test. Suite is the fixture deriving from
// it, so that every suite has a folder of its own.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "tests/common/temp_folder.h"

namespace occ::test {

template <typename Suite>
class SuiteFolderTest : public ::testing::Test {
 protected:
  static void MakeSuiteFolder(const std::string& prefix) {
    Folder() = std::make_unique<TempFolder>(prefix);
  }
  static void TearDownTestSuite() { Folder().reset(); }
  // `name` in the suite's folder.
  static std::string Path(const std::string& name) { return (Folder()->path() / name).string(); }

 private:
  static std::unique_ptr<TempFolder>& Folder() {
    static std::unique_ptr<TempFolder> folder;
    return folder;
  }
};

}  // namespace occ::test
