// Issue 14, meshes and generation as a hostile user feeds them: meshes of
// very many components (the table layout's footprint merge never finished),
// headers declaring counts the file cannot hold (16 GB from 309 bytes),
// models of several materials as targets (label used twice), absurd config
// numbers (reported as another field), and staging folders of killed runs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "dataset/atomic_io.h"
#include "tests/common/cli.h"

namespace {

namespace fs = std::filesystem;

using occ::test::Occbench;
using occ::test::Quote;
using occ::test::ReadText;
using occ::test::RunResult;
using occ::test::Shell;
using occ::test::TempFolder;

const std::string kModels = OCC_MODELS_DIR;

// The tiny preset with `model` as its target.
std::string TinyTarget(const std::string& model) {
  nlohmann::json j = {{"preset", "tiny"},
                      {"objects",
                       {{{"model", model}, {"size_mm", 110}, {"count", 1}, {"role", "target"}},
                        {{"model", {"cup", "fruit", "teapot"}},
                         {"size_mm", 100},
                         {"count", 3},
                         {"role", "distractor"}}}}};
  return j.dump();
}

void Write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// The shell prefix that caps a command at `mb` MB of memory: `ulimit -v`,
// except under AddressSanitizer (make test-sanitize), whose shadow memory
// alone reserves terabytes of address space (no instrumented process starts
// under a ulimit -v). There ASan's own caps hold: one allocation past `mb`
// and a resident size past it both stop the process with a report (a
// failure the test sees), where ulimit makes the allocation fail.
std::string MemoryCap(int mb) {
#if defined(__SANITIZE_ADDRESS__)
  return "ASAN_OPTIONS=\"$ASAN_OPTIONS:max_allocation_size_mb=" + std::to_string(mb) +
         ":hard_rss_limit_mb=" + std::to_string(mb) + "\" ";
#else
  return "ulimit -v " + std::to_string(mb * 1000) + "; ";
#endif
}

// generate with `config`, at most timeout_s seconds and 3 GB of memory.
RunResult Generate(const TempFolder& tmp, const std::string& name, const std::string& config,
                   int timeout_s) {
  const fs::path file = tmp.path() / (name + ".json");
  Write(file, config);
  return Shell(MemoryCap(3000) + Quote(OCC_BINARY) + " generate --config " + Quote(file.string()) +
                   " --out " + Quote((tmp.path() / name).string()),
               timeout_s);
}

TEST(HostileMesh, ManyComponentMeshesGenerateAsTargets) {
  TempFolder tmp;
  for (const char* m : {"PLY/Wuson.ply", "STL/3DSMaxExport.STL"}) {
    SCOPED_TRACE(m);
    const auto t0 = std::chrono::steady_clock::now();
    const RunResult r =
        Generate(tmp, fs::path(m).stem().string(), TinyTarget(kModels + "/" + m), 120);
    EXPECT_EQ(r.status, 0) << r.out;  // 124: the 300 s hang of issue 14
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 120);
  }
}

TEST(HostileMesh, MultiMaterialModelIsOneAnnotatedInstance) {
  TempFolder tmp;
  for (const char* m : {"FBX/spider.fbx", "Collada/teapots.DAE"}) {
    SCOPED_TRACE(m);
    const std::string name = fs::path(m).stem().string();
    const RunResult r = Generate(tmp, name, TinyTarget(kModels + "/" + m), 300);
    ASSERT_EQ(r.status, 0) << r.out;  // was 2: "instances[1].label: label 0 used twice"
    // One GT entry and one mask per object: the target and 3 distractors.
    const fs::path scene = tmp.path() / name / "test" / "000000";
    const nlohmann::json gt = nlohmann::json::parse(ReadText(scene / "scene_gt.json"));
    for (const auto& [im, list] : gt.items()) {
      ASSERT_EQ(list.size(), 4u) << im;
      EXPECT_EQ(list[0]["obj_id"], 1) << im;
    }
    EXPECT_TRUE(fs::exists(scene / "mask_visib" / "000000_000000.png"));
    EXPECT_FALSE(fs::exists(scene / "mask_visib" / "000000_000004.png"));
    const RunResult v = Occbench("verify --data " + Quote((tmp.path() / name).string()));
    EXPECT_EQ(v.status, 0) << v.out;
  }
}

TEST(HostileMesh, DeclaredCountsTheFileCannotHoldAreRefusedUnread) {
  TempFolder tmp;
  const std::string oom = kModels + "/invalid/OutOfMemory.off";
  // 2 GB of address space: assimp's 12-16 GB allocation fails or is refused.
  const RunResult m = Shell(MemoryCap(2000) + Quote(OCC_BINARY) + " mvee " + Quote(oom), 60);
  EXPECT_EQ(m.status, 2) << m.out;
  EXPECT_NE(m.out.find("OutOfMemory.off"), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("353535235358 vertices"), std::string::npos) << m.out;
  const RunResult g = Generate(tmp, "oom", TinyTarget(oom), 60);
  EXPECT_EQ(g.status, 2) << g.out;
  EXPECT_NE(g.out.find("OutOfMemory.off"), std::string::npos) << g.out;
  EXPECT_FALSE(fs::exists(tmp.path() / "oom"));

  // A PLY declaring 10^9 faces in 200 bytes; an ASCII and a binary one that fit.
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face ";
  Write(tmp.path() / "huge.ply", header +
                                     "1000000000\nproperty list uchar int vertex_indices\n"
                                     "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const RunResult p = Occbench("mvee " + Quote((tmp.path() / "huge.ply").string()), 60);
  EXPECT_EQ(p.status, 2) << p.out;
  EXPECT_NE(p.out.find("huge.ply"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("1000000000 face"), std::string::npos) << p.out;
  const std::string tetra =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3";  // no last newline
  Write(tmp.path() / "ok.ply", tetra);
  const RunResult ok = Occbench("mvee " + Quote((tmp.path() / "ok.ply").string()), 60);
  EXPECT_EQ(ok.status, 0) << ok.out;
  Write(tmp.path() / "ok.off",
        "OFF\n# a comment\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
        "3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n");
  const RunResult off = Occbench("mvee " + Quote((tmp.path() / "ok.off").string()), 60);
  EXPECT_EQ(off.status, 0) << off.out;
  Write(tmp.path() / "short.off", "OFF\n40000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const RunResult sh = Occbench("mvee " + Quote((tmp.path() / "short.off").string()), 60);
  EXPECT_EQ(sh.status, 2) << sh.out;
  EXPECT_NE(sh.out.find("40000 vertices"), std::string::npos) << sh.out;
}

TEST(HostileMesh, EveryValidOffAndPlyTestModelPassesTheHeaderCheck) {
  // The check refuses only what cannot be: no file assimp reads is refused.
  // Three PLY test models that assimp does not read either ("Mesh contains
  // no faces", an empty file) are refused by the check, with the reason.
  const std::map<std::string, std::string> refused = {
      {"pond.0.ply", "the file ends within element vertex item 70048"},
      {"issue623.ply", "expected a list length for vertex_indices"},
      // Empty: the check now runs on every .ply (assimp takes a file for
      // PLY by its extension too), and refuses it before assimp does.
      {"empty.ply", "without an end_header line"}};
  int checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(kModels)) {
    std::string ext = e.path().extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!e.is_regular_file() || (ext != ".ply" && ext != ".off")) continue;
    if (e.path().filename() == "OutOfMemory.off") continue;
    const RunResult r =
        Shell(MemoryCap(3000) + Quote(OCC_BINARY) + " mvee " + Quote(e.path().string()), 60);
    ++checked;
    const auto known = refused.find(e.path().filename().string());
    if (known != refused.end()) {
      EXPECT_EQ(r.status, 2) << e.path() << r.out;
      EXPECT_NE(r.out.find(known->second), std::string::npos) << e.path() << r.out;
      continue;
    }
    EXPECT_EQ(r.out.find("refused before reading"), std::string::npos) << e.path() << r.out;
  }
  EXPECT_GT(checked, 10);
}

struct BadNumber {
  std::string patch;  // merged into the tiny preset
  const char* field;
};

TEST(HostileConfig, AbsurdNumbersNameTheirOwnField) {
  TempFolder tmp;
  const std::vector<BadNumber> cases = {
      {R"({"objects": [{"model": "duck", "size_mm": 1e308}]})", "objects[0].size_mm"},
      {R"({"objects": [{"model": "duck", "size_mm": 1e-300}]})", "objects[0].size_mm"},
      {R"({"layout": {"gap_mm": 1e308}})", "layout.gap_mm"},
      {R"({"layout": {"radius_mm": 1e308}})", "layout.radius_mm"},
      {R"({"layout": {"margin": 1e308}})", "layout.margin"},
      {R"({"camera": {"jitter": {"position_mm": 1e308}}})", "camera.jitter.position_mm"},
      {R"({"camera": {"jitter": {"radius_mm": 1e308}}})", "camera.jitter.radius_mm"},
      {R"({"camera": {"jitter": {"look_at_mm": 1e308}}})", "camera.jitter.look_at_mm"},
      {R"({"camera": {"jitter": {"roll_deg": 1e308}}})", "camera.jitter.roll_deg"},
      {R"({"camera": {"jitter": {"elevation_deg": 1e308}}})", "camera.jitter.elevation_deg"},
      {R"({"camera": {"look_at_offset_mm": 1e308}})", "camera.look_at_offset_mm"},
      {R"({"visibility": {"min_visible_px": 1e308}})", "visibility.min_visible_px"},
  };
  int i = 0;
  for (const BadNumber& c : cases) {
    SCOPED_TRACE(c.patch);
    nlohmann::json j = nlohmann::json::parse(c.patch);
    j["preset"] = "tiny";
    const std::string name = "bad" + std::to_string(i++);
    const RunResult r = Generate(tmp, name, j.dump(), 60);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(std::string("'") + c.field + "'"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("expected a number within"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(tmp.path() / name));
  }
}

std::vector<fs::path> Staging(const fs::path& target) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(target.parent_path()))
    if (e.path().filename().string().rfind(target.filename().string() + ".tmp-", 0) == 0)
      out.push_back(e.path());
  return out;
}

TEST(Staging, AKilledWritersFolderIsRemovedByTheNextLiveOnesAreKept) {
  TempFolder tmp;
  const fs::path target = tmp.path() / "out";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    occ::StagedDirectory s(target, false);
    occ::WriteFile(s.path() / "half.txt", "half");
    ::kill(::getpid(), SIGKILL);  // no destructor runs
    ::_exit(0);
  }
  int st = 0;
  ASSERT_EQ(::waitpid(child, &st, 0), child);
  ASSERT_TRUE(WIFSIGNALED(st));
  ASSERT_EQ(Staging(target).size(), 2u);  // the folder and its lock file
  {
    occ::StagedDirectory live(target, false);  // removes the dead one's
    EXPECT_EQ(Staging(target).size(), 2u);     // its own folder and lock
    EXPECT_TRUE(fs::exists(live.path()));
    occ::StagedDirectory other(target, false);  // keeps the live one's
    EXPECT_TRUE(fs::exists(live.path()));
    EXPECT_EQ(Staging(target).size(), 4u);
  }
  EXPECT_TRUE(Staging(target).empty());
  {
    occ::StagedDirectory s(target, false);
    occ::WriteFile(s.path() / "whole.txt", "whole");
    s.Commit();
  }
  EXPECT_TRUE(Staging(target).empty());
  EXPECT_EQ(ReadText(target / "whole.txt"), "whole");
  EXPECT_FALSE(fs::exists(target / "half.txt"));
}

TEST(Staging, KilledGenerateIsCleanedUpByTheNextRun) {
  TempFolder tmp;
  const fs::path out = tmp.path() / "duck";
  // The duck preset takes seconds: kill -9 it once its staging folder exists.
  const std::string cmd = Quote(OCC_BINARY) + " generate --preset duck --threads 1 --out " +
                          Quote(out.string()) + " > /dev/null 2>&1 & echo $!";
  const RunResult started = Shell(cmd, 10);
  const pid_t pid = std::stoi(started.out);
  bool staged = false;
  for (int i = 0; i < 400 && !staged; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    for (const fs::path& p : Staging(out)) staged = staged || fs::is_directory(p);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(pid, SIGKILL);
  for (int i = 0; i < 200 && ::kill(pid, 0) == 0; ++i)  // reaped by sh's init
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  ASSERT_TRUE(staged);
  ASSERT_FALSE(fs::exists(out));
  ASSERT_FALSE(Staging(out).empty());  // what issue 14 found left behind
  const RunResult again = Occbench("generate --preset tiny --out " + Quote(out.string()));
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_TRUE(Staging(out).empty());
  EXPECT_TRUE(fs::exists(out / "MANIFEST.sha256"));
}

}  // namespace
