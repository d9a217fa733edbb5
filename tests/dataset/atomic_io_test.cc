// Atomic files and staged output folders: outputs appear whole or not at all.
#include "dataset/atomic_io.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;
using test::Entries;

TEST(AtomicIo, WriteFileAtomicReplacesAndLeavesNoTemporary) {
  test::TempFolder dir;
  const fs::path p = dir.path() / "a.json";
  WriteFileAtomic(p, "first");
  WriteFileAtomic(p, "second, longer");
  EXPECT_EQ(ReadFileBytes(p), "second, longer");
  EXPECT_EQ(Entries(dir.path()), std::vector<std::string>{"a.json"});
}

TEST(AtomicIo, WriteIntoMissingFolderFailsAndLeavesNothing) {
  test::TempFolder dir;
  try {
    WriteFileAtomic(dir.path() / "no" / "a.json", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kFailure);
    EXPECT_NE(std::string(e.what()).find("a.json"), std::string::npos);
  }
  EXPECT_TRUE(Entries(dir.path()).empty());
}

TEST(AtomicIo, ReadMissingFileIsBadInputNamingIt) {
  test::TempFolder dir;
  try {
    ReadFileBytes(dir.path() / "missing.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), (dir.path() / "missing.json").string());
  }
}

TEST(StagedDirectory, CommitRenamesIntoPlace) {
  test::TempFolder dir;
  const fs::path target = dir.path() / "sub" / "out";
  {
    StagedDirectory staged(target, false);
    EXPECT_EQ(staged.path().parent_path(), target.parent_path());
    EXPECT_FALSE(fs::exists(target));
    WriteFile(staged.path() / "x.txt", "hello");
    staged.Commit();
    EXPECT_TRUE(staged.committed());
  }
  EXPECT_EQ(ReadFileBytes(target / "x.txt"), "hello");
  EXPECT_EQ(Entries(dir.path() / "sub"), std::vector<std::string>{"out"});
}

TEST(StagedDirectory, ExceptionLeavesNothingBehind) {
  test::TempFolder dir;
  const fs::path target = dir.path() / "out";
  try {
    StagedDirectory staged(target, false);
    fs::create_directories(staged.path() / "train" / "000000");
    WriteFile(staged.path() / "train" / "000000" / "a.png", "partial");
    throw std::runtime_error("renderer failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(Entries(dir.path()).empty());
}

TEST(StagedDirectory, RefusesExistingTargetWithoutForce) {
  test::TempFolder dir;
  const fs::path target = dir.path() / "out";
  fs::create_directory(target);
  WriteFile(target / "old.txt", "old");
  try {
    StagedDirectory staged(target, false);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), target.string());
    EXPECT_NE(e.message().find("--force"), std::string::npos);
  }
  EXPECT_EQ(ReadFileBytes(target / "old.txt"), "old");
  EXPECT_EQ(Entries(dir.path()), std::vector<std::string>{"out"});
}

TEST(StagedDirectory, ForceReplacesWholeFolder) {
  test::TempFolder dir;
  const fs::path target = dir.path() / "out";
  fs::create_directory(target);
  WriteFile(target / "old.txt", "old");
  WriteFile(target / "dataset.json", "{}");
  {
    StagedDirectory staged(target, true, "dataset.json");
    WriteFile(staged.path() / "new.txt", "new");
    EXPECT_EQ(ReadFileBytes(target / "old.txt"), "old");  // untouched so far
    staged.Commit();
  }
  EXPECT_EQ(Entries(target), std::vector<std::string>{"new.txt"});
  EXPECT_EQ(Entries(dir.path()), std::vector<std::string>{"out"});
}

TEST(StagedDirectory, ForceRefusesFolderWithoutMarker) {
  test::TempFolder dir;
  const fs::path target = dir.path() / "home";
  fs::create_directory(target);
  WriteFile(target / "thesis.tex", "precious");
  EXPECT_THROW(StagedDirectory(target, true, "dataset.json"), Error);
  EXPECT_EQ(ReadFileBytes(target / "thesis.tex"), "precious");
  // An empty folder is fine.
  fs::create_directory(dir.path() / "empty");
  StagedDirectory ok(dir.path() / "empty", true, "dataset.json");
  ok.Commit();
}

TEST(StagedDirectory, ForceRefusesFileAndCurrentDirectory) {
  test::TempFolder dir;
  WriteFile(dir.path() / "file", "x");
  EXPECT_THROW(StagedDirectory(dir.path() / "file", true), Error);
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  EXPECT_THROW(StagedDirectory(dir.path(), true), Error);
  EXPECT_THROW(StagedDirectory(dir.path().parent_path(), true), Error);
  fs::current_path(cwd);
}

TEST(StagedDirectory, TrailingSlashNamesTheSameFolder) {
  test::TempFolder dir;
  {
    StagedDirectory staged(dir.path() / "out/", false);
    WriteFile(staged.path() / "a", "a");
    staged.Commit();
  }
  EXPECT_EQ(ReadFileBytes(dir.path() / "out" / "a"), "a");
}

}  // namespace
}  // namespace occ
