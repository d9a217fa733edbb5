// The occbench executable as a user runs it: exit statuses, --help for every
// verb, `mvee` output, and every file under assimp-testmodels fed to `mvee`
// (each must give 0 or 2, never a crash).
#include "tests/common/cli.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace {

using occ::test::Quote;
using occ::test::RunResult;

const std::string kModels = OCC_MODELS_DIR;

// Every command of this suite is a quick one, bounded at 120 s rather than
// cli.h's hang guard: `mvee` of a test model or broken file that takes
// longer (status 124) fails its test as a crash does.
constexpr int kQuickTimeoutS = 120;

RunResult Occbench(const std::string& args) { return occ::test::Occbench(args, kQuickTimeoutS); }

TEST(Cli, HelpForEveryVerb) {
  EXPECT_EQ(Occbench("--help").status, 0);
  for (const char* verb : {"generate", "detect", "estimate", "score", "sweep", "leaderboard",
                           "show", "verify", "demo", "mvee", "perf", "train-detector", "merge"}) {
    SCOPED_TRACE(verb);
    const RunResult r = Occbench(std::string(verb) + " --help");
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find(verb), std::string::npos);
  }
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(Occbench("").status, 2);
  EXPECT_EQ(Occbench("no-such-verb").status, 2);
  EXPECT_EQ(Occbench("mvee").status, 2);  // MESH is required
  EXPECT_EQ(Occbench("detect --data x").status, 2);
  EXPECT_EQ(Occbench("perf --repeats 0").status, 2);
}

TEST(Cli, LeaderboardOfAMissingFolderIsBadInputNamingIt) {
  const RunResult r = Occbench("leaderboard --results /nonexistent/results --out /nonexistent/lb");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/results"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--results"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("not yet available"), std::string::npos) << r.out;
}

TEST(Cli, MveeJsonDescribesAnEnclosingEllipsoid) {
  const RunResult r = Occbench("mvee --json " + Quote(kModels + "/Collada/duck.dae"));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["center"].size(), 3u);
  ASSERT_EQ(j["axes"].size(), 3u);
  ASSERT_EQ(j["R"].size(), 9u);
  const double a = j["axes"][0], b = j["axes"][1], c = j["axes"][2];
  EXPECT_GE(a, b);
  EXPECT_GE(b, c);
  EXPECT_GT(c, 0);
  EXPECT_NEAR(j["volume"].get<double>(), 4.0 / 3.0 * M_PI * a * b * c, 1e-9 * a * b * c);
  // R is orthonormal with det +1 (row-major).
  std::array<std::array<double, 3>, 3> R;
  for (int i = 0; i < 9; ++i) R[i / 3][i % 3] = j["R"][i];
  const double det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) -
                     R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
                     R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
  EXPECT_NEAR(det, 1, 1e-9);
  // Text output too.
  const RunResult t = Occbench("mvee " + Quote(kModels + "/OBJ/spider.obj"));
  EXPECT_EQ(t.status, 0);
  EXPECT_NE(t.out.find("volume:"), std::string::npos);
}

TEST(Cli, KnownBrokenModelsExitTwoNamingTheFile) {
  for (const std::string rel :
       {"glTF2/IndexOutOfRange/IndexOutOfRange.gltf",
        "glTF2/IndexOutOfRange/AllIndicesOutOfRange.gltf", "glTF2/MissingBin/BoxTextured.gltf",
        "glTF2/SchemaFailures/sceneWrongType.gltf", "glTF2/wrongTypes/badArray.gltf",
        "glTF2/wrongTypes/badNumber.gltf", "glTF2/wrongTypes/badObject.gltf",
        "glTF2/wrongTypes/badString.gltf", "glTF2/wrongTypes/badUint.gltf", "invalid/empty.obj",
        "invalid/malformed.obj", "invalid/empty.ply", "OBJ/point_cloud.obj", "no/such/file.obj"}) {
    SCOPED_TRACE(rel);
    const std::string path = kModels + "/" + rel;
    const RunResult r = Occbench("mvee " + Quote(path));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(path), std::string::npos) << r.out;
  }
}

TEST(Cli, NoModelFileCrashesMvee) {
  // Every file of assimp-testmodels: a model gives its MVEE (0), anything
  // assimp rejects or that has no volume gives a clear error (2).
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kModels)) {
    if (entry.is_regular_file()) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GT(files.size(), 100u);
  std::vector<RunResult> runs(files.size());
  std::atomic<size_t> next{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 2; ++w) {
    workers.emplace_back([&] {
      for (size_t i; (i = next++) < files.size();) runs[i] = Occbench("mvee " + Quote(files[i]));
    });
  }
  for (auto& t : workers) t.join();
  int ok = 0, bad = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    SCOPED_TRACE(files[i]);
    const int st = runs[i].status;
    EXPECT_TRUE(st == 0 || st == 2) << "status " << st << ": " << runs[i].out;
    if (st == 0) ++ok;
    if (st == 2) {
      ++bad;
      EXPECT_NE(runs[i].out.find(files[i]), std::string::npos) << runs[i].out;
    }
  }
  EXPECT_GT(ok, 50);
  std::printf("mvee over %zu files: %d ok, %d rejected\n", files.size(), ok, bad);
}

}  // namespace
