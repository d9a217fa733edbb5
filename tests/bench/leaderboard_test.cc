// The leaderboard: grouping (never mixing dataset hashes), outside methods
// beside bundled ones, Markdown and CSV, and index.html opened in headless
// Chromium (tables, plots, sorting by clicking, a screenshot).
#include "bench/leaderboard.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "bench/leaderboard_model.h"
#include "bench/result_file.h"
#include "dataset/atomic_io.h"
#include "tests/common/cli.h"

namespace occ {
namespace {

namespace fs = std::filesystem;
using test::Quote;

const std::string kDuck(64, 'a'), kCups(64, 'c');

ResultFile Result2d(const std::string& dataset, const std::string& name, const std::string& method,
                    double ap) {
  ResultFile r;
  r.task = "detection2d";
  r.method = method;
  r.dataset = dataset;
  r.params = {{"dataset_name", name}, {"detector", method}};
  r.metrics = {{"AP_star", ap},   {"AP80", ap + 1},         {"MR_star", 100 - ap},
               {"MR80", 99 - ap}, {"APtheta_star", ap / 2}, {"gts", 40}};
  r.breakdowns["visibility"] = Json::array();
  for (int b = 0; b < 3; ++b) {
    r.breakdowns["visibility"].push_back(
        {{"range", {0.2 * b, 0.2 * b + 0.2}}, {"AP_star", ap * (b + 1) / 3}});
  }
  r.command = "occbench detect --method " + method + " && occbench score";
  r.timing = {{"detect_s", 1.5}, {"score_s", 0.5}};
  return r;
}

ResultFile Result3d(const std::string& method, int views, double ratio, double o3d) {
  ResultFile r;
  r.task = "estimation3d";
  r.method = method;
  r.dataset = kDuck;
  r.params = {{"dataset_name", "duck"},
              {"estimator", method},
              {"view_count", views > 0 ? Json(views) : Json()},
              {"view_ratio", views > 0 ? Json() : Json(ratio)}};
  r.metrics = {
      {"O3D", o3d}, {"angle_deg", 10.0}, {"position_mm", 3.0}, {"estimable", 5}, {"failed", 0}};
  r.command = "occbench estimate --method " + method;
  return r;
}

// A results folder: duck (2D: two bundled detectors and an outside method
// scored with `occbench score`; 3D: two estimators at ratios 1, 1/2, 1/4
// and K = 4, 8), cups (2D: one detector and a failed cell), and files that
// are not results.
fs::path MakeResults(const fs::path& dir) {
  const fs::path res = dir / "results";
  fs::create_directories(res / "duck");
  fs::create_directories(res / "cups");
  fs::create_directories(res / "outside");
  WriteResult(res / "duck" / "detect-bbox.json", Result2d(kDuck, "duck", "bbox", 30));
  ResultFile unc = Result2d(kDuck, "duck", "ellipse-unc", 70);
  unc.extra["calibration"] = {
      {"within_one_sigma",
       {{"dx", 0.6}, {"dy", 0.7}, {"da", 0.65}, {"db", 0.7}, {"dtheta", 0.8}, {"ds", 0.5}}},
      {"spearman_sigma_obs_divergence", 0.4}};
  WriteResult(res / "duck" / "detect-ellipse-unc.json", unc);
  // An outside method's own `occbench score` output: no sweep parameters.
  ResultFile outside = Result2d(kDuck, "", "my-method", 50);
  outside.params = {{"detections", "mine.json"}, {"by", "visibility"}};
  outside.command = "occbench score --data duck --detections 'mine, \"v2\".json' --out x.json";
  WriteResult(res / "outside" / "mine.json", outside);
  int n = 0;
  for (const char* m : {"e-var", "evar-kl"}) {
    for (double q : {1.0, 0.5, 0.25}) {
      WriteResult(res / "duck" / ("est-" + std::to_string(n++) + ".json"),
                  Result3d(m, 0, q, 60 + 10 * q + (m[1] == 'v' ? 5 : 0)));
    }
    for (int k : {4, 8}) {
      WriteResult(res / "duck" / ("est-" + std::to_string(n++) + ".json"),
                  Result3d(m, k, 0, 40 + k));
    }
  }
  WriteResult(res / "cups" / "detect-bbox.json", Result2d(kCups, "cups", "bbox", 20));
  ResultFile failed;
  failed.task = "detection2d";
  failed.method = "maskfit";
  failed.dataset = kCups;
  failed.status = "failed";
  failed.error = "detect/cups/maskfit exited with status 1";
  failed.params = {{"dataset_name", "cups"}};
  WriteResult(res / "cups" / "detect-maskfit.json", failed);
  WriteFileAtomic(res / "duck" / "detections.json",
                  R"({"format": "occbench-detections/1", "detections": []})");
  WriteFileAtomic(res / "notes.txt", "not json");
  return res;
}

TEST(Leaderboard, GroupsByTaskAndDatasetHashWithOutsideMethodsBeside) {
  test::TempFolder tmp("occ_lb_test");
  const fs::path res = MakeResults(tmp.path());
  const std::vector<LeaderboardEntry> entries = CollectResults(res);
  ASSERT_EQ(entries.size(), 3u + 10 + 2);  // the detections file is skipped
  const lb::Model m = lb::BuildModel(entries, "results/");
  ASSERT_EQ(m.tables.size(), 3u);
  for (const lb::Table& t : m.tables) {
    for (const lb::Row& r : t.rows) {
      EXPECT_EQ(r.entry->result.dataset, t.dataset_hash) << "mixed datasets in " << t.title;
      EXPECT_EQ(r.entry->result.task, t.task);
    }
  }
  // cups before duck (first seen in path order), 2D before 3D.
  EXPECT_EQ(m.tables[0].dataset_hash, kCups);
  EXPECT_EQ(m.tables[1].dataset_hash, kDuck);
  EXPECT_EQ(m.tables[1].rows.size(), 3u);
  EXPECT_EQ(m.tables[1].rows[2].method, "my-method");
  EXPECT_EQ(m.tables[2].task, "estimation3d");
  EXPECT_EQ(m.tables[2].rows.size(), 10u);
  EXPECT_EQ(m.tables[0].rows[1].failed, true);
}

TEST(Leaderboard, MarkdownHasThePaperTablesAndCsvOneRowPerResult) {
  test::TempFolder tmp("occ_lb_test");
  const fs::path res = MakeResults(tmp.path());
  const LeaderboardTables t = WriteLeaderboard(res, tmp.path() / "lb");
  // O3D table: methods as rows, settings as columns, from all views down.
  EXPECT_NE(t.markdown.find("| method | 1 | 1/2 | 1/4 | K=4 | K=8 |"), std::string::npos)
      << t.markdown;
  EXPECT_NE(t.markdown.find("| evar-kl | 75.0 | 70.0 | 67.5 | 44.0 | 48.0 |"), std::string::npos)
      << t.markdown;
  EXPECT_NE(t.markdown.find("| my-method | 50.0 | 51.0 | 50.0 | 49.0 | 25.0 |"), std::string::npos)
      << t.markdown;
  EXPECT_NE(t.markdown.find("Failed cells"), std::string::npos);
  // CSV: a header and one line per result; the quoted command survives.
  std::vector<std::string> lines;
  std::string line;
  bool quoted = false;
  for (char c : t.csv) {
    if (c == '"') quoted = !quoted;
    if (c == '\n' && !quoted) {
      lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  ASSERT_EQ(lines.size(), 1u + 15);
  bool found = false;
  for (const std::string& l : lines) {
    if (l.find("my-method") != std::string::npos) {
      found = true;
      EXPECT_NE(
          l.find(R"("occbench score --data duck --detections 'mine, ""v2"".json' --out x.json")"),
          std::string::npos)
          << l;
    }
  }
  EXPECT_TRUE(found);
  for (const char* f : {"index.html", "leaderboard.md", "leaderboard.csv"}) {
    EXPECT_TRUE(fs::is_regular_file(tmp.path() / "lb" / f)) << f;
  }
}

TEST(Leaderboard, ViewCountTableEndsWithAllViews) {
  test::TempFolder tmp("occ_lb_test");
  const fs::path res = tmp.path() / "r";
  fs::create_directories(res);
  int n = 0;
  for (int k : {8, 0, 4}) {
    WriteResult(res / ("e" + std::to_string(n++) + ".json"),
                Result3d("e-var", k, k ? 0 : 1.0, 50 + k));
  }
  const LeaderboardTables t = WriteLeaderboard(res, tmp.path() / "lb");
  EXPECT_NE(t.markdown.find("| method | K=4 | K=8 | all |"), std::string::npos) << t.markdown;
  EXPECT_NE(t.markdown.find("| e-var | 54.0 | 58.0 | 50.0 |"), std::string::npos) << t.markdown;
}

TEST(Leaderboard, MalformedResultFileIsBadInputNamingIt) {
  test::TempFolder tmp("occ_lb_test");
  const fs::path res = tmp.path() / "r";
  fs::create_directories(res);
  WriteFileAtomic(res / "broken.json", R"({"format": "occbench-result/1", "task": "detection9"})");
  const test::RunResult r =
      test::Occbench("leaderboard --results " + Quote(res) + " --out " + Quote(tmp.path() / "lb"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("broken.json"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("task"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(tmp.path() / "lb" / "index.html"));
}

// The page as Chromium sees it after its scripts ran.
std::string DumpDom(const fs::path& html, const std::string& fragment, const fs::path& profile) {
  const test::RunResult r = test::Shell(
      "chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage "
      "--user-data-dir=" +
          Quote(profile) + " --dump-dom " +
          Quote("file://" + fs::absolute(html).string() + fragment) + " 2>/dev/null",
      120);
  EXPECT_EQ(r.status, 0) << r.out;
  return r.out;
}

// The tbody rows of table `id`, each as its cells' data-v values.
std::vector<std::vector<std::string>> Rows(const std::string& dom, const std::string& id) {
  std::vector<std::vector<std::string>> rows;
  const size_t start = dom.find("<table class=\"lb\" id=\"" + id + "\"");
  if (start == std::string::npos) return rows;
  const size_t body = dom.find("<tbody>", start), end = dom.find("</tbody>", start);
  const std::string tb = dom.substr(body, end - body);
  const std::regex tr("<tr[^>]*>(.*?)</tr>"), v("data-v=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(tb.begin(), tb.end(), tr); it != std::sregex_iterator();
       ++it) {
    const std::string cells = (*it)[1];
    std::vector<std::string> row;
    for (auto c = std::sregex_iterator(cells.begin(), cells.end(), v); c != std::sregex_iterator();
         ++c)
      row.push_back((*c)[1]);
    rows.push_back(row);
  }
  return rows;
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(LeaderboardPage, ChromiumShowsTablesAndPlotsAndSortsByClick) {
  ASSERT_EQ(test::Shell("command -v chromium").status, 0)
      << "Debian's chromium is needed (make test installs it)";
  test::TempFolder tmp("occ_lb_page");
  const fs::path res = MakeResults(tmp.path());
  WriteLeaderboard(res, tmp.path() / "lb");
  const fs::path html = tmp.path() / "lb" / "index.html";
  const fs::path profile = tmp.path() / "profile";

  const std::string dom = DumpDom(html, "", profile);
  ASSERT_NE(dom.find("occbench leaderboard"), std::string::npos) << dom.substr(0, 500);
  EXPECT_EQ(Count(dom, "<table class=\"lb\""), 3);
  EXPECT_EQ(Rows(dom, "t0").size(), 2u);   // cups: bbox, failed maskfit
  EXPECT_EQ(Rows(dom, "t1").size(), 3u);   // duck 2D, the outside method included
  EXPECT_EQ(Rows(dom, "t2").size(), 10u);  // duck 3D
  // Plots: cups AP*-vs-visibility; duck AP*-vs-visibility and calibration;
  // duck O3D against ratio and against K.
  EXPECT_EQ(Count(dom, "<figure class=\"plot\""), 5);
  for (const char* id : {"t1-vis", "t1-cal", "t2-ratio", "t2-count"}) {
    EXPECT_NE(dom.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
  const size_t ratio = dom.find("id=\"t2-ratio\"");
  const std::string ratio_svg = dom.substr(ratio, dom.find("</figure>", ratio) - ratio);
  EXPECT_EQ(Count(ratio_svg, "<polyline class=\"series\""), 2);  // e-var, evar-kl
  EXPECT_EQ(Count(ratio_svg, "<circle"), 6);                     // 2 methods x 3 ratios
  // Every row links its reproduce command, which is on the page.
  EXPECT_EQ(Count(dom, "class=\"repro\""), 15);
  EXPECT_NE(dom.find("id=\"cmd-0\""), std::string::npos);

  // As loaded: methods in name order.
  auto column = [](const std::vector<std::vector<std::string>>& rows, size_t c) {
    std::vector<std::string> out;
    for (const auto& r : rows) out.push_back(r.at(c));
    return out;
  };
  EXPECT_EQ(column(Rows(dom, "t1"), 0),
            (std::vector<std::string>{"bbox", "ellipse-unc", "my-method"}));
  // One click on AP* sorts ascending, a second descending.
  const std::string asc = DumpDom(html, "#sort=t1:1", profile);
  EXPECT_EQ(column(Rows(asc, "t1"), 0),
            (std::vector<std::string>{"bbox", "my-method", "ellipse-unc"}));
  const std::string desc = DumpDom(html, "#sort=t1:1:desc", profile);
  EXPECT_EQ(column(Rows(desc, "t1"), 0),
            (std::vector<std::string>{"ellipse-unc", "my-method", "bbox"}));
  // Text columns sort as text; the 3D table by O3D puts the best first.
  const std::string by_o3d = DumpDom(html, "#sort=t2:2:desc", profile);
  const auto o3d = column(Rows(by_o3d, "t2"), 2);
  ASSERT_EQ(o3d.size(), 10u);
  for (size_t i = 1; i < o3d.size(); ++i) EXPECT_GE(std::stod(o3d[i - 1]), std::stod(o3d[i]));
  EXPECT_EQ(std::stod(o3d[0]), 75.0);

  // A screenshot, kept beside the test binary for people to look at.
  const fs::path shot = fs::absolute("leaderboard_screenshot.png");
  fs::remove(shot);
  const test::RunResult s = test::Shell(
      "chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --user-data-dir=" +
          Quote(profile) + " --window-size=1280,2000 --screenshot=" + Quote(shot) + " " +
          Quote("file://" + html.string()),
      120);
  ASSERT_EQ(s.status, 0) << s.out;
  ASSERT_TRUE(fs::is_regular_file(shot));
  EXPECT_EQ(ReadFileBytes(shot).substr(1, 3), "PNG");
}

}  // namespace
}  // namespace occ
