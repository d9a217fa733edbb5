// MANIFEST.sha256 against GNU sha256sum, and tamper detection.
#include "dataset/manifest.h"

#include <gtest/gtest.h>

#include "dataset/atomic_io.h"
#include "dataset/layout.h"
#include "dataset/sha256.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

// A small dataset-shaped tree, including names whose order differs between
// bytewise and natural sorting ("B" < "a", "10" < "9").
void MakeTree(const fs::path& root) {
  fs::create_directories(root / "train" / "000000" / "rgb");
  fs::create_directories(root / "models");
  WriteFile(root / "dataset.json", "{}\n");
  WriteFile(root / "models" / "models_info.json", "{\"1\": {}}\n");
  WriteFile(root / "train" / "000000" / "rgb" / "000009.png", "nine");
  WriteFile(root / "train" / "000000" / "rgb" / "000010.png", "ten");
  WriteFile(root / "train" / "000000" / "B.txt", "");
  WriteFile(root / "train" / "000000" / "a.txt", std::string(100000, 'x'));
}

int Shell(const std::string& command) { return test::Shell(command).status; }

TEST(Manifest, SortedListingWithoutTheManifestItself) {
  test::TempFolder dir;
  MakeTree(dir.path());
  WriteFile(dir.path() / kManifestName, "stale");
  EXPECT_EQ(
      ListDatasetFiles(dir.path()),
      (std::vector<std::string>{"dataset.json", "models/models_info.json", "train/000000/B.txt",
                                "train/000000/a.txt", "train/000000/rgb/000009.png",
                                "train/000000/rgb/000010.png"}));
}

TEST(Manifest, Sha256sumCheckPassesAndFormatMatchesSha256sum) {
  test::TempFolder dir;
  MakeTree(dir.path());
  const std::string hash = WriteManifest(dir.path());
  const std::string cd = "cd '" + dir.path().string() + "' && ";
  EXPECT_EQ(Shell(cd + "sha256sum -c --quiet --strict MANIFEST.sha256"), 0);
  // GNU sha256sum over the same sorted list writes the same bytes.
  ASSERT_EQ(Shell(cd +
                  "find . -type f ! -path ./MANIFEST.sha256 | sed 's|^\\./||' "
                  "| LC_ALL=C sort | xargs sha256sum > ../gnu_manifest_" +
                  dir.path().filename().string()),
            0);
  const fs::path gnu =
      dir.path().parent_path() / ("gnu_manifest_" + dir.path().filename().string());
  const std::string gnu_bytes = ReadFileBytes(gnu);
  fs::remove(gnu);
  EXPECT_EQ(ReadFileBytes(dir.path() / kManifestName), gnu_bytes);
  EXPECT_EQ(hash, DatasetHash(dir.path()));
  EXPECT_EQ(hash, Sha256Hex(gnu_bytes));
  EXPECT_TRUE(VerifyManifest(dir.path()).ok());
  EXPECT_NO_THROW(CheckManifest(dir.path()));
}

TEST(Manifest, SameTreeSameHash) {
  test::TempFolder a, b;
  MakeTree(a.path());
  MakeTree(b.path());
  EXPECT_EQ(WriteManifest(a.path()), WriteManifest(b.path()));
}

TEST(Manifest, TamperingIsDetected) {
  test::TempFolder dir;
  MakeTree(dir.path());
  WriteManifest(dir.path());
  WriteFile(dir.path() / "train/000000/rgb/000009.png", "NINE");
  fs::remove(dir.path() / "train/000000/B.txt");
  WriteFile(dir.path() / "train/000000/rgb/000011.png", "eleven");
  const ManifestCheck check = VerifyManifest(dir.path());
  EXPECT_FALSE(check.ok());
  EXPECT_EQ(check.mismatched, std::vector<std::string>{"train/000000/rgb/000009.png"});
  EXPECT_EQ(check.missing, std::vector<std::string>{"train/000000/B.txt"});
  EXPECT_EQ(check.extra, std::vector<std::string>{"train/000000/rgb/000011.png"});
  EXPECT_NE(check.Summary().find("mismatched: train/000000/rgb/000009.png"), std::string::npos);
  try {
    CheckManifest(dir.path());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), (dir.path() / kManifestName).string());
    EXPECT_EQ(e.field(), "train/000000/B.txt");
  }
  const std::string cd = "cd '" + dir.path().string() + "' && ";
  EXPECT_NE(Shell(cd + "sha256sum -c --quiet MANIFEST.sha256 2>/dev/null "
                       ">/dev/null"),
            0);
}

TEST(Manifest, MalformedManifestNamesTheLine) {
  const std::string good(64, 'a');
  EXPECT_EQ(ParseManifest(good + "  x/y.png\n" + good + " *z\n", "M").size(), 2u);
  for (const std::string& bad :
       {good + " x\n", std::string(63, 'a') + "  x\n", good + "  /etc/passwd\n", good + "  ../up\n",
        std::string(64, 'g') + "  x\n"}) {
    try {
      ParseManifest(good + "  ok\n" + bad, "M");
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_EQ(e.field(), "line 2");
    }
  }
  test::TempFolder dir;
  EXPECT_THROW(VerifyManifest(dir.path()), Error);  // no manifest
  EXPECT_THROW(DatasetHash(dir.path()), Error);
}

}  // namespace
}  // namespace occ
