// Hostile inputs through the occbench executable, as issue 14 found them:
// JSON nested 100,000 deep (configs, a config extending a preset, detections,
// sweep configs, result files), duplicate keys, /dev/zero as a detections
// file, absurd visibility bin widths, arguments that are not UTF-8, and
// result files that are truncated, mistyped, empty where a list is read, or
// symbolic link loops. Each must exit 2 with a message naming the file (or
// the option) and what is wrong: no crash, no hang, no exit 0 or 1.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "tests/common/tiny_dataset.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;

std::string Nested(int depth) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += "{\"a\": ";
  s += "1";
  for (int i = 0; i < depth; ++i) s += "}";
  return s;
}

void Save(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Exit 2, the message naming `names`, and short (no 50 MB echo).
void ExpectBadInput(const RunResult& r, const std::string& names) {
  EXPECT_EQ(r.status, 2) << r.out.substr(0, 2000);
  EXPECT_NE(r.out.find(names), std::string::npos) << r.out.substr(0, 2000);
  EXPECT_LT(r.out.size(), 2000u) << r.out.substr(0, 2000);
}

// data_: the shared tiny dataset (tests/common/tiny_dataset.h), read only;
// the tests that damage a dataset copy it into their folder first.
class HostileInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { tmp_ = new TempFolder("occ_hostile_test"); }
  static void TearDownTestSuite() { delete tmp_; }
  fs::path Path(const std::string& name) const { return tmp_->path() / name; }

  static TempFolder* tmp_;
  const fs::path data_ = TinyDataset();
};
TempFolder* HostileInput::tmp_ = nullptr;

TEST_F(HostileInput, DeepConfigsExitTwoNamingTheFileAndTheDepthLimit) {
  const std::string deep = Nested(100000);
  for (const std::string& text : {deep, "{\"preset\": \"tiny\", \"image\": " + deep + "}",
                                  "{\"preset\": \"tiny\", \"objects\": [" + deep + "]}"}) {
    const fs::path cfg = Path("deep.json");
    Save(cfg, text);
    const RunResult r = Occbench("generate --config " + Quote(cfg.string()) + " --out " +
                                 Quote(Path("never").string()));
    ExpectBadInput(r, cfg.string());
    EXPECT_NE(r.out.find("nesting depth limit"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(Path("never")));
  }
  const fs::path sweep = Path("deep_sweep.json");
  Save(sweep, "{\"format\": \"occbench-sweep/1\", \"name\": " + deep + "}");
  const RunResult s = Occbench("sweep --config " + Quote(sweep.string()) + " --out " +
                               Quote(Path("sweep_out").string()));
  ExpectBadInput(s, sweep.string());
  EXPECT_NE(s.out.find("nesting depth limit"), std::string::npos) << s.out;
}

TEST_F(HostileInput, DuplicateKeysInAConfigExitTwoNamingTheKey) {
  const fs::path cfg = Path("dup.json");
  Save(cfg, R"({"preset": "tiny", "image": {"width": 64, "width": 80}})");
  const RunResult r = Occbench("generate --config " + Quote(cfg.string()) + " --out " +
                               Quote(Path("never").string()));
  ExpectBadInput(r, cfg.string());
  EXPECT_NE(r.out.find("image.width"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duplicate key"), std::string::npos) << r.out;
}

// 10 MB: a config over 16 MiB is refused for its size before any value is read.
TEST_F(HostileInput, ALongValueIsQuotedShort) {
  const fs::path cfg = Path("long.json");
  Save(cfg,
       "{\"preset\": \"tiny\", \"layout\": {\"kind\": \"" + std::string(10'000'000, 'k') + "\"}}");
  const RunResult r = Occbench("generate --config " + Quote(cfg.string()) + " --out " +
                               Quote(Path("never").string()));
  ExpectBadInput(r, "layout.kind");
  EXPECT_NE(r.out.find("(10000000 bytes)"), std::string::npos) << r.out.substr(0, 2000);
  fs::remove(cfg);
}

TEST_F(HostileInput, DetectionsDeepDuplicatedOrDevZeroExitTwo) {
  const fs::path deep = Path("deep_dets.json");
  Save(deep, "{\"format\": \"occbench-detections/1\", \"detections\": [" + Nested(100000) + "]}");
  const fs::path dup = Path("dup_dets.json");
  Save(dup, R"({"format": "occbench-detections/1", "detections": [], "detections": []})");
  for (const fs::path& f : {deep, dup, fs::path("/dev/zero")}) {
    SCOPED_TRACE(f);
    const RunResult r = Occbench("score --data " + Quote(data_.string()) + " --detections " +
                                     Quote(f.string()) + " --out " + Quote(Path("r.json").string()),
                                 60);
    ExpectBadInput(r, f.string());
  }
}

TEST_F(HostileInput, AbsurdBinWidthsAreRefusedNamingTheOption) {
  Save(Path("empty_dets.json"), R"({"format": "occbench-detections/1", "detections": []})");
  for (const char* w : {"1e-7", "0.0009", "1e-300"}) {
    SCOPED_TRACE(w);
    const RunResult r =
        Occbench("score --data " + Quote(data_.string()) + " --detections " +
                     Quote(Path("empty_dets.json").string()) + " --by visibility --bin-width " + w +
                     " --out " + Quote(Path("r.json").string()),
                 60);
    ExpectBadInput(r, "--bin-width");
    EXPECT_NE(r.out.find("1000"), std::string::npos) << r.out;
  }
}

TEST_F(HostileInput, ArgumentsThatAreNotUtf8AreRefusedNamingThem) {
  const fs::path mesh = Path("caf\xe9.obj");
  Save(mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
  ExpectBadInput(Occbench("mvee --json " + Quote(mesh.string())), "MESH");
  ExpectBadInput(Occbench("score --data " + Quote(data_.string()) + " --detections " +
                          Quote(Path("empty_dets.json").string()) + " --out " +
                          Quote(Path("r\xff.json").string())),
                 "--out");
  EXPECT_FALSE(fs::exists(Path("r\xff.json")));
}

// A result file as `occbench score` writes it, with `patch` in place of
// the default breakdowns and params.
std::string ResultText(const std::string& params, const std::string& breakdowns) {
  return R"({"breakdowns": )" + breakdowns + R"(, "command": "occbench score", )" +
         R"("dataset": ")" + std::string(64, 'a') +
         R"(", "extra": {}, "format": "occbench-result/1", "method": "m", )" +
         R"("metrics": {"AP_star": 50.0}, "occbench_version": "x", "params": )" + params +
         R"(, "status": "ok", "task": "detection2d", "timing": {}})";
}

TEST_F(HostileInput, BadResultFilesMakeTheLeaderboardExitTwoNamingTheFile) {
  const std::string good_params = R"({"dataset_name": "duck", "visibility_bin": [0.1, 0.3]})";
  const std::string good_bins = R"({"visibility": [{"range": [0, 0.5], "AP_star": 40}]})";
  struct Case {
    std::string name, text, names;
  };
  const std::string good = ResultText(good_params, good_bins);
  const std::vector<Case> cases = {
      {"string_bin", ResultText(R"({"visibility_bin": ["a", 0.3]})", good_bins),
       "params.visibility_bin"},
      {"empty_bin", ResultText(R"({"visibility_bin": []})", good_bins), "params.visibility_bin"},
      {"name_number", ResultText(R"({"dataset_name": 5})", good_bins), "params.dataset_name"},
      {"empty_range", ResultText(good_params, R"({"visibility": [{"range": []}]})"),
       "breakdowns.visibility[0].range"},
      {"string_range", ResultText(good_params, R"({"visibility": [{"range": ["0", 1]}]})"),
       "breakdowns.visibility[0].range"},
      {"truncated", good.substr(0, good.size() / 2), "not valid JSON"},
      {"truncated_early", good.substr(0, 30), "not valid JSON"},
      {"deep", ResultText(Nested(100000), good_bins), "nesting depth limit"},
      {"duplicate", ResultText(R"({"dataset_name": "a", "dataset_name": "b"})", good_bins),
       "params.dataset_name"},
  };
  {
    const fs::path res = Path("res_good");
    Save(res / "a.json", good);
    const RunResult r = Occbench("leaderboard --results " + Quote(res.string()) + " --out " +
                                 Quote(Path("lb_good").string()));
    ASSERT_EQ(r.status, 0) << r.out;
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path res = Path("res_" + c.name);
    Save(res / "good.json", good);
    Save(res / "sub" / (c.name + ".json"), c.text);
    const RunResult r = Occbench("leaderboard --results " + Quote(res.string()) + " --out " +
                                 Quote(Path("lb_" + c.name).string()));
    ExpectBadInput(r, (res / "sub" / (c.name + ".json")).string());
    EXPECT_NE(r.out.find(c.names), std::string::npos) << r.out;
  }
}

TEST_F(HostileInput, SymlinkLoopsUnderResultsExitTwoNamingThePath) {
  const fs::path res = Path("res_loop");
  Save(res / "good.json", ResultText(R"({"dataset_name": "duck"})", R"({"visibility": []})"));
  fs::create_symlink("loop.json", res / "loop.json");
  const RunResult r = Occbench("leaderboard --results " + Quote(res.string()) + " --out " +
                               Quote(Path("lb_loop").string()));
  ExpectBadInput(r, (res / "loop.json").string());
}

// A copy of the tiny dataset with `link` -> `target` made inside it.
fs::path DatasetWithLink(const fs::path& data, const fs::path& copy, const std::string& link,
                         const std::string& target) {
  fs::remove_all(copy);
  fs::copy(data, copy, fs::copy_options::recursive);
  fs::create_symlink(target, copy / link);
  return copy / link;
}

// Symbolic link loops inside a dataset: scene-named links pointing at each
// other in the split folder (detect was exit 1, "filesystem error"), a link
// to itself beside a scene's images, and a folder link back to the scene
// (verify passed it: exit 0).
TEST_F(HostileInput, SymlinkLoopsInADatasetExitTwoNamingThePath) {
  struct Case {
    std::string name, link, target, other_link, other_target;
  };
  const std::vector<Case> cases = {
      {"scenes", "test/000001", "000002", "test/000002", "000001"},
      {"self", "test/000000/rgb/loop.png", "loop.png", "", ""},
      {"folder", "test/000000/depth/up", "..", "", ""},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path copy = Path("loop_" + c.name);
    const fs::path link = DatasetWithLink(data_, copy, c.link, c.target);
    if (!c.other_link.empty()) fs::create_symlink(c.other_target, copy / c.other_link);
    const RunResult d = Occbench("detect --data " + Quote(copy.string()) + " --method bbox --out " +
                                 Quote(Path("loop_dets.json").string()));
    if (c.name == "scenes") {
      ExpectBadInput(d, (copy / "test").string());
      EXPECT_NE(d.out.find("symbolic link"), std::string::npos) << d.out;
    }
    const RunResult v = Occbench("verify --data " + Quote(copy.string()));
    EXPECT_EQ(v.status, 2) << v.out;
    EXPECT_NE(v.out.find(link.string()), std::string::npos) << v.out;
    EXPECT_NE(v.out.find("symbolic link"), std::string::npos) << v.out;
  }
}

// A split name past the file system's name limit (NAME_MAX 255: the COCO
// export's instances_SPLIT.json) was exit 1 with the whole name echoed; a
// config under 16 MiB can hold a 10 MB one.
TEST_F(HostileInput, ALongSplitNameIsRefusedQuotedShort) {
  for (size_t n : {size_t{10'000'000}, size_t{300}}) {
    SCOPED_TRACE(n);
    const fs::path cfg = Path("split.json");
    Save(cfg, "{\"preset\": \"tiny\", \"split\": \"" + std::string(n, 's') + "\"}");
    const RunResult r = Occbench("generate --config " + Quote(cfg.string()) + " --out " +
                                 Quote(Path("never").string()));
    ExpectBadInput(r, "split");
    EXPECT_NE(r.out.find("(" + std::to_string(n) + " bytes)"), std::string::npos)
        << r.out.substr(0, 2000);
    EXPECT_FALSE(fs::exists(Path("never")));
    fs::remove(cfg);
  }
  // The split a dataset's dataset.json names, 50 MB of it, as detect reads it.
  const fs::path copy = Path("split_ds");
  fs::remove_all(copy);
  fs::copy(data_, copy, fs::copy_options::recursive);
  std::string info = ReadText(copy / "dataset.json");
  const std::string key = "\"split\": \"test\"";
  ASSERT_NE(info.find(key), std::string::npos);
  info.replace(info.find(key), key.size(), "\"split\": \"" + std::string(50'000'000, 's') + "\"");
  Save(copy / "dataset.json", info);
  const RunResult d = Occbench("detect --data " + Quote(copy.string()) + " --method bbox --out " +
                               Quote(Path("split_dets.json").string()));
  ExpectBadInput(d, "config.split");
  EXPECT_NE(d.out.find("(50000000 bytes)"), std::string::npos) << d.out.substr(0, 2000);
  fs::remove_all(copy);
}

// A 10 MB model name or mesh path was echoed whole in the message.
TEST_F(HostileInput, ALongModelNameOrMeshPathIsQuotedShort) {
  for (const std::string& model :
       {std::string(10'000'000, 'm'), "/" + std::string(10'000'000, 'm')}) {
    const fs::path cfg = Path("model.json");
    Save(cfg, R"({"preset": "tiny", "objects": [{"model": ")" + model + R"(", "count": 1}]})");
    const RunResult r = Occbench("generate --config " + Quote(cfg.string()) + " --out " +
                                 Quote(Path("never").string()));
    ExpectBadInput(r, "(" + std::to_string(model.size()) + " bytes)");
    EXPECT_FALSE(fs::exists(Path("never")));
    fs::remove(cfg);
  }
}

// An object count of 2^32 + 1 read as an int was 1 (exit 0).
TEST_F(HostileInput, CountsPastIntAreRefusedNamingTheField) {
  for (const std::string& count :
       {std::string("4294967297"), std::string("[1, 4294967297]"),
        std::string("[4294967297, 4294967297]"), std::string("18446744073709551615"),
        std::string("-4294967295")}) {
    SCOPED_TRACE(count);
    const fs::path cfg = Path("count.json");
    Save(cfg, R"({"preset": "tiny", "objects": [{"model": "duck", "count": )" + count + "}]}");
    const RunResult r = Occbench("generate --config " + Quote(cfg.string()) + " --out " +
                                 Quote(Path("never").string()));
    ExpectBadInput(r, "objects[0].count");
    EXPECT_FALSE(fs::exists(Path("never")));
  }
}

// --seed -5 was read as 2^64 - 5 (exit 0); 2^64 and hex likewise passed.
// (oracle-noise detections carry inst_ids: estimate reads them as they are.)
TEST_F(HostileInput, SeedsThatAreNotNonNegative64BitDecimalsAreRefused) {
  for (const char* seed : {"-5", "-0", "18446744073709551616", "0x10", "+5", "1.5", ""}) {
    SCOPED_TRACE(seed);
    const RunResult g = Occbench("generate --preset tiny --seed " + Quote(seed) + " --out " +
                                 Quote(Path("never").string()));
    ExpectBadInput(g, "--seed");
    EXPECT_FALSE(fs::exists(Path("never")));
    const RunResult d = Occbench("detect --data " + Quote(data_.string()) +
                                 " --method oracle-noise --noise 1 --seed " + Quote(seed) +
                                 " --out " + Quote(Path("never.json").string()));
    ExpectBadInput(d, "--seed");
    EXPECT_FALSE(fs::exists(Path("never.json")));
  }
  const RunResult ok = Occbench("detect --data " + Quote(data_.string()) +
                                " --method oracle-noise --noise 1 --seed 18446744073709551615" +
                                " --out " + Quote(Path("max_seed.json").string()));
  EXPECT_EQ(ok.status, 0) << ok.out;
  // estimate --view-seed -5 was taken as "no seed" (-1 meant none): exit 0.
  for (const char* seed : {"-5", "-1", "18446744073709551616"}) {
    SCOPED_TRACE(seed);
    const RunResult e = Occbench("estimate --data " + Quote(data_.string()) + " --detections " +
                                 Quote(Path("max_seed.json").string()) +
                                 " --method bbox-plus --view-ratio 0.5 --view-seed " + Quote(seed) +
                                 " --out " + Quote(Path("never.json").string()));
    ExpectBadInput(e, "--view-seed");
    EXPECT_FALSE(fs::exists(Path("never.json")));
  }
  const RunResult e = Occbench("estimate --data " + Quote(data_.string()) + " --detections " +
                               Quote(Path("max_seed.json").string()) +
                               " --method bbox-plus --view-ratio 0.5 --view-seed " +
                               "18446744073709551615 --out " + Quote(Path("est.json").string()));
  EXPECT_EQ(e.status, 0) << e.out;
}

}  // namespace
}  // namespace occ::test
