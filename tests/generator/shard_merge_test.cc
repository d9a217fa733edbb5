// `generate --shard I/N` and `merge` as a user runs them, without Slurm: the
// shards merged are byte for byte the one-process dataset, and merge refuses
// (exit 2, naming the shard, nothing written) a missing shard, an incomplete
// one and one made with another seed.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;

// Every file under dir (relative path -> bytes).
std::map<std::string, std::string> Files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      out[e.path().lexically_relative(dir).generic_string()] = ReadText(e.path());
  return out;
}

// The two folders hold the same files with the same bytes.
void ExpectSameTree(const fs::path& a, const fs::path& b) {
  const auto fa = Files(a), fb = Files(b);
  ASSERT_FALSE(fa.empty());
  std::vector<std::string> na, nb;
  for (const auto& [k, v] : fa) na.push_back(k);
  for (const auto& [k, v] : fb) nb.push_back(k);
  ASSERT_EQ(na, nb);
  for (const auto& [k, v] : fa) EXPECT_TRUE(v == fb.at(k)) << k << " differs";
}

// The tiny preset with five scenes, so that 3 shards hold 2, 2 and 1
// scenes.
const char* kTiny5 = R"({"preset": "tiny", "name": "tiny5", "scenes": 5})";

fs::path WriteConfig(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

std::string ShardArgs(const fs::path& base, int n) {
  std::string s;
  for (int i = 0; i < n; ++i)
    s += " " + (base / ("shard-" + std::to_string(i) + "-of-" + std::to_string(n))).string();
  return s;
}

TEST(ShardMerge, TinyAsThreeShardsIsTheOneProcessDataset) {
  const TempFolder tmp("occ_shard_merge");
  // tiny has one scene: shards 1 and 2 hold none, and still merge.
  const fs::path one = tmp.path() / "occ_sm_tiny_one", base = tmp.path() / "occ_sm_tiny_shards",
                 merged = tmp.path() / "occ_sm_tiny_merged";
  ASSERT_EQ(Occbench("generate --preset tiny --seed 5 --out " + one.string()).status, 0);
  for (int i = 0; i < 3; ++i) {
    const RunResult r =
        Occbench("generate --preset tiny --seed 5 --shard " + std::to_string(i) + "/3 --out " +
                 (base / ("shard-" + std::to_string(i) + "-of-3")).string());
    ASSERT_EQ(r.status, 0) << r.out;
  }
  const RunResult m = Occbench("merge --out " + merged.string() + ShardArgs(base, 3));
  ASSERT_EQ(m.status, 0) << m.out;
  EXPECT_EQ(ReadText(merged / "MANIFEST.sha256"), ReadText(one / "MANIFEST.sha256"));
  ExpectSameTree(one, merged);
  for (const auto& p : {one, base, merged}) fs::remove_all(p);
}

TEST(ShardMerge, FiveScenesAsThreeShardsAndEveryRefusal) {
  const TempFolder tmp("occ_shard_merge");
  const fs::path cfg = WriteConfig(tmp.path() / "occ_sm_tiny5.json", kTiny5);
  const fs::path one = tmp.path() / "occ_sm5_one", base = tmp.path() / "occ_sm5_shards",
                 merged = tmp.path() / "occ_sm5_merged";
  ASSERT_EQ(
      Occbench("generate --config " + cfg.string() + " --threads 2 --out " + one.string()).status,
      0);
  for (int i = 0; i < 3; ++i) {
    const RunResult r =
        Occbench("generate --config " + cfg.string() + " --threads 1 --shard " + std::to_string(i) +
                 "/3 --out " + (base / ("shard-" + std::to_string(i) + "-of-3")).string());
    ASSERT_EQ(r.status, 0) << r.out;
  }
  // A shard's own files are the one-process run's (shard 1: scenes 1 and 4).
  const fs::path s1 = base / "shard-1-of-3";
  EXPECT_TRUE(fs::exists(s1 / "test/000004/scene_gt.json"));
  EXPECT_FALSE(fs::exists(s1 / "test/000000"));
  EXPECT_FALSE(fs::exists(s1 / "test/000002"));
  for (const auto& [rel, bytes] : Files(s1 / "test" / "000004"))
    EXPECT_TRUE(bytes == ReadText(one / "test" / "000004" / rel)) << rel;
  EXPECT_EQ(ReadText(s1 / "dataset.json"), ReadText(one / "dataset.json"));

  // Merged: the one-process dataset, given in any order or as the parent.
  RunResult m = Occbench("merge --out " + merged.string() + " " + (base / "shard-2-of-3").string() +
                         " " + (base / "shard-0-of-3").string() + " " + s1.string());
  ASSERT_EQ(m.status, 0) << m.out;
  EXPECT_EQ(ReadText(merged / "MANIFEST.sha256"), ReadText(one / "MANIFEST.sha256"));
  ExpectSameTree(one, merged);
  m = Occbench("merge --force --out " + merged.string() + " " + base.string());
  ASSERT_EQ(m.status, 0) << m.out;
  ExpectSameTree(one, merged);
  // `sha256sum -c` accepts the merged manifest.
  EXPECT_EQ(Shell("cd '" + merged.string() + "' && sha256sum --quiet -c MANIFEST.sha256").status,
            0);

  const fs::path out = tmp.path() / "occ_sm5_refused";
  auto refused = [&](const std::string& shards, const std::string& named, const std::string& why) {
    const RunResult r = Occbench("merge --out " + out.string() + " " + shards);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(named), std::string::npos) << "expected '" << named << "' in: " << r.out;
    EXPECT_NE(r.out.find(why), std::string::npos) << "expected '" << why << "' in: " << r.out;
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(out.parent_path()))
      EXPECT_EQ(e.path().filename().string().find(out.filename().string() + ".tmp"),
                std::string::npos)
          << "staging folder left: " << e.path();
  };
  const std::string s0 = (base / "shard-0-of-3").string(), s2 = (base / "shard-2-of-3").string();
  // Missing: index 1 absent.
  refused(s0 + " " + s2, "shard 1/3", "missing");
  // Incomplete: no completion marker; a scene file gone.
  const fs::path broken = tmp.path() / "occ_sm5_broken";
  fs::copy(s1, broken, fs::copy_options::recursive);
  fs::remove(broken / "shard.json");
  refused(s0 + " " + broken.string() + " " + s2, broken.string(), "no completion marker");
  fs::remove_all(broken);
  fs::copy(s1, broken, fs::copy_options::recursive);
  fs::remove(broken / "test/000004/rgb/000003.png");
  refused(s0 + " " + broken.string() + " " + s2, broken.string(),
          "1 missing (test/000004/rgb/000003.png)");
  // A file changed after the shard was written.
  fs::remove_all(broken);
  fs::copy(s1, broken, fs::copy_options::recursive);
  std::ofstream(broken / "test/000001/scene_gt.json", std::ios::app) << " ";
  refused(s0 + " " + broken.string() + " " + s2, broken.string(), "1 different");
  // Another seed.
  const fs::path other = tmp.path() / "occ_sm5_seed9";
  ASSERT_EQ(Occbench("generate --config " + cfg.string() + " --seed 9 --shard 1/3 --out " +
                     other.string())
                .status,
            0);
  refused(s0 + " " + other.string() + " " + s2, other.string(), "another seed: 9");
  // Another shard count, and the same shard twice.
  const fs::path four = tmp.path() / "occ_sm5_of4";
  ASSERT_EQ(
      Occbench("generate --config " + cfg.string() + " --shard 1/4 --out " + four.string()).status,
      0);
  refused(s0 + " " + four.string() + " " + s2, four.string(), "one of 4 shards");
  refused(s0 + " " + s1.string() + " " + s1.string() + " " + s2, s1.string(), "given twice");
  // A whole dataset is not a shard.
  refused(s0 + " " + one.string() + " " + s2, one.string(), "no completion marker");

  for (const auto& p : {one, base, merged, broken, other, four}) fs::remove_all(p);
  fs::remove(cfg);
}

TEST(ShardMerge, BadShardSpecsExitTwo) {
  const TempFolder tmp("occ_shard_merge");
  const fs::path out = tmp.path() / "occ_sm_bad_spec";
  for (const char* spec : {"3/3", "1", "-1/3", "a/b", "0/0", "1/2/3"}) {
    const RunResult r =
        Occbench(std::string("generate --preset tiny --shard ") + spec + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << spec << ": " << r.out;
    EXPECT_NE(r.out.find("--shard"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
  }
  // Launcher options without a launcher are usage errors.
  const RunResult r = Occbench("generate --preset tiny --shards 3 --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace occ::test
