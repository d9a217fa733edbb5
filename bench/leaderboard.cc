// Leaderboard: collecting result files, grouping them, Markdown and CSV.
#include "bench/leaderboard.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "bench/leaderboard_model.h"
#include "bench/sweep.h"
#include "dataset/atomic_io.h"
#include "dataset/json_util.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

namespace {

// The .json files under dir, sorted. A path that cannot be examined (a
// symbolic link loop, a folder that cannot be listed) is bad input naming it.
std::vector<fs::path> JsonFilesUnder(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  fs::path last = dir;  // the entry before a listing error
  fs::recursive_directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    last = p;
    std::error_code sec;
    const fs::file_status st = fs::status(p, sec);
    if (sec && sec != std::errc::no_such_file_or_directory) {
      // ELOOP: a symbolic link loop (a dangling link is simply not a file).
      throw BadInput(p.string(), "--results", "cannot read this path: " + sec.message());
    }
    if (fs::is_regular_file(st) && p.extension() == ".json") files.push_back(p);
  }
  if (ec) {
    throw BadInput(last.string(), "--results", "cannot list the folder here: " + ec.message());
  }
  std::sort(files.begin(), files.end());
  return files;
}

const Json* Member(const Json& obj, const char* key) {
  if (!obj.is_object()) return nullptr;
  const auto it = obj.find(key);
  return it == obj.end() || it->is_null() ? nullptr : &*it;
}

void CheckBin(const Json& v, const std::string& file, const std::string& field) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    throw BadInput(file, field, "expected [lo, hi], two numbers, got " + ShortValue(v.dump()));
  }
}

// What the leaderboard reads of a result's free-form members (params,
// breakdowns), checked here so that a wrong type is bad input naming the
// field, never a library exception or a read past a list's end later.
void CheckLeaderboardFields(const ResultFile& r, const std::string& file) {
  for (const char* key : {"dataset_name", "dataset_group", "detector"}) {
    const Json* v = Member(r.params, key);
    if (v && !v->is_string()) {
      throw BadInput(file, std::string("params.") + key,
                     "expected a string, got " + ShortValue(v->dump()));
    }
  }
  if (const Json* v = Member(r.params, "visibility_bin")) {
    CheckBin(*v, file, "params.visibility_bin");
  }
  // The metrics the tables show (SPEC section 5): numbers, or null where a
  // cell has none; a string would be shown as missing, hiding the error.
  for (const char* key :
       {"AP_star", "AP80", "MR_star", "MR80", "APtheta_star", "O3D", "angle_deg", "position_mm"}) {
    const Json* v = Member(r.metrics, key);
    if (v && !v->is_number() && !v->is_null()) {
      throw BadInput(file, std::string("metrics.") + key,
                     "expected a number, got " + ShortValue(v->dump()));
    }
  }
  const Json* vis = Member(r.breakdowns, "visibility");
  if (!vis) return;
  if (!vis->is_array()) {
    throw BadInput(file, "breakdowns.visibility",
                   "expected a list of bins, got " + ShortValue(vis->dump()));
  }
  for (size_t i = 0; i < vis->size(); ++i) {
    const std::string field = "breakdowns.visibility[" + std::to_string(i) + "]";
    const Json& e = (*vis)[i];
    const Json* range = Member(e, "range");
    if (!range) throw BadInput(file, field + ".range", "expected [lo, hi], missing");
    CheckBin(*range, file, field + ".range");
  }
}

}  // namespace

std::vector<LeaderboardEntry> CollectResults(const fs::path& dir) {
  if (!fs::is_directory(dir)) {
    throw BadInput(dir.string(), "--results", "expected a folder of result files");
  }
  std::vector<LeaderboardEntry> out;
  for (const fs::path& f : JsonFilesUnder(dir)) {
    const std::string text = ReadFileBytes(f, kResultFileLimit);
    // Every .json file here must be JSON (a truncated result file is bad
    // input, not a file to skip); only those that say they are results are
    // read as results. Detections, estimates and anything else are not ours
    // to judge here.
    const Json j = ParseJson(text, f.string());
    if (!j.is_object() || !j.contains("format") || j.at("format") != kResultFormat) {
      continue;
    }
    ResultFile r = DecodeResult(text, f.string());
    CheckLeaderboardFields(r, f.string());
    out.push_back({fs::relative(f, dir), std::move(r)});
  }
  return out;
}

namespace lb {

double Metric(const Row& r, const char* key) {
  const Json& m = r.entry->result.metrics;
  if (!m.contains(key) || !m.at(key).is_number()) return std::nan("");
  return m.at(key).get<double>();
}

std::string Fmt(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

namespace {

// The view setting of an estimation result: a sweep's params, else the
// estimates file's own (what an outside method's `score` recorded).
void ViewSetting(const Json& params, Row& row) {
  const Json* p = &params;
  if (!params.contains("views") && params.contains("estimation")) {
    p = &params.at("estimation");
  }
  const Json& vc = p->contains("view_count") ? p->at("view_count")
                   : p->contains("views")    ? p->at("views")
                                             : Json();
  if (vc.is_number_integer() && vc.get<int>() > 0) {
    row.view_count = vc.get<int>();
    row.views_label = "K=" + std::to_string(row.view_count);
    return;
  }
  const double r = p->contains("view_ratio") && p->at("view_ratio").is_number()
                       ? p->at("view_ratio").get<double>()
                       : 0;
  row.view_ratio = r > 0 ? r : 1;
  row.views_label = RatioLabel(row.view_ratio);
}

}  // namespace

Model BuildModel(const std::vector<LeaderboardEntry>& entries, const std::string& results_href) {
  Model m;
  m.results_href = results_href;
  // (task order, dataset hash) -> table; a failed cell whose dataset was
  // never made has no hash and gets a table of its own dataset name.
  std::map<std::pair<int, std::string>, Table> tables;
  std::map<std::pair<int, std::string>, size_t> first_seen;  // table order
  std::map<std::string, int> command_index;
  for (const LeaderboardEntry& e : entries) {
    const ResultFile& r = e.result;
    const Json& p = r.params;
    const std::string name = p.value("dataset_name", "");
    const std::string key = r.dataset.empty() ? "unmade:" + name : r.dataset;
    const std::pair<int, std::string> tk = {r.task == "detection2d" ? 0 : 1, key};
    first_seen.emplace(tk, first_seen.size());
    Table& t = tables[tk];
    t.task = r.task;
    t.dataset_hash = r.dataset;
    if (!name.empty() && t.title.find(name) == std::string::npos) {
      t.title += (t.title.empty() ? "" : ", ") + name;
    }
    if (p.contains("dataset_group") && p.at("dataset_group").is_string()) {
      t.dataset_group = p.at("dataset_group").get<std::string>();
    }
    if (p.contains("visibility_bin") && p.at("visibility_bin").is_array()) {
      t.visibility_bin = {p.at("visibility_bin")[0].get<double>(),
                          p.at("visibility_bin")[1].get<double>()};
    }
    Row row;
    row.entry = &e;
    row.method = r.method.empty() ? "(unnamed)" : r.method;
    row.failed = r.status == "failed";
    row.error = r.error;
    row.task_is_3d = r.task == "estimation3d";
    if (row.task_is_3d) ViewSetting(p, row);
    if (row.task_is_3d && p.contains("detector") && p.at("detector").is_string()) {
      row.detector = p.at("detector").get<std::string>();
    }
    for (auto it = r.timing.begin(); it != r.timing.end(); ++it) {
      if (it->is_number()) row.seconds += it->get<double>();
    }
    auto [ci, inserted] = command_index.emplace(r.command, int(m.commands.size()));
    if (inserted) m.commands.push_back(r.command);
    row.command_index = ci->second;
    t.rows.push_back(row);
  }
  std::vector<std::pair<std::pair<int, size_t>, Table*>> ordered;
  for (auto& [k, t] : tables) ordered.push_back({{k.first, first_seen.at(k)}, &t});
  std::sort(ordered.begin(), ordered.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [k, tp] : ordered) {
    Table& t = *tp;
    if (t.title.empty()) t.title = "dataset";
    // Estimators run on several detectors' detections: name the detector.
    std::set<std::string> detectors;
    for (const Row& r : t.rows)
      if (r.task_is_3d) detectors.insert(r.detector);
    if (detectors.size() > 1) {
      for (Row& r : t.rows)
        if (r.task_is_3d && !r.detector.empty()) r.method += " (" + r.detector + ")";
    }
    if (!t.dataset_hash.empty()) t.title += " (" + t.dataset_hash.substr(0, 12) + ")";
    // A view-count table (K settings, and all views as the only ratio):
    // all views is "all", after the largest K. Otherwise ratios from all
    // views down, then the K settings.
    bool counts = false, other_ratios = false;
    for (const Row& r : t.rows) {
      counts |= r.view_count > 0;
      other_ratios |= r.view_count == 0 && r.view_ratio != 1;
    }
    const bool all_last = counts && !other_ratios;
    if (all_last) {
      for (Row& r : t.rows)
        if (r.view_count == 0 && r.task_is_3d) r.views_label = "all";
    }
    // Methods in name order, then the view settings.
    std::stable_sort(t.rows.begin(), t.rows.end(), [all_last](const Row& a, const Row& b) {
      if (a.method != b.method) return a.method < b.method;
      if ((a.view_count > 0) != (b.view_count > 0)) {
        return all_last ? a.view_count > 0 : a.view_count == 0;
      }
      if (a.view_count != b.view_count) return a.view_count < b.view_count;
      return a.view_ratio > b.view_ratio;
    });
    m.tables.push_back(std::move(t));
  }
  return m;
}

}  // namespace lb

namespace {

using lb::Fmt;
using lb::Metric;

std::string EscapeMd(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string Markdown(const lb::Model& m) {
  std::string md = "# occbench leaderboard\n";
  if (m.tables.empty()) md += "\nNo result files found.\n";
  for (const lb::Table& t : m.tables) {
    md += "\n## " + std::string(t.task == "detection2d" ? "2D detection" : "3D estimation") + ": " +
          EscapeMd(t.title) + "\n\n";
    if (t.task == "detection2d") {
      md += "| method | AP* | AP80 | MR* | MR80 | APθ* |\n|---|---:|---:|---:|---:|---:|\n";
      for (const lb::Row& r : t.rows) {
        md += "| " + EscapeMd(r.method) + " |";
        if (r.failed) {
          md += " failed | | | | |\n";
          continue;
        }
        for (const char* k : {"AP_star", "AP80", "MR_star", "MR80", "APtheta_star"}) {
          md += " " + Fmt(Metric(r, k)) + " |";
        }
        md += "\n";
      }
      continue;
    }
    // Paper Tables I and II: rows methods, columns view settings.
    std::vector<std::string> settings, methods;
    std::map<std::pair<std::string, std::string>, const lb::Row*> cell;
    for (const lb::Row& r : t.rows) {
      if (std::find(settings.begin(), settings.end(), r.views_label) == settings.end())
        settings.push_back(r.views_label);
      if (std::find(methods.begin(), methods.end(), r.method) == methods.end())
        methods.push_back(r.method);
      cell[{r.method, r.views_label}] = &r;
    }
    auto table = [&](const std::string& caption, const char* key) {
      std::string s = caption + "\n\n| method |";
      std::string sep = "|---|";
      for (const std::string& v : settings) {
        s += " " + v + " |";
        sep += "---:|";
      }
      s += "\n" + sep + "\n";
      for (const std::string& me : methods) {
        s += "| " + EscapeMd(me) + " |";
        for (const std::string& v : settings) {
          auto it = cell.find({me, v});
          s += " " +
               (it == cell.end()     ? std::string("")
                : it->second->failed ? std::string("failed")
                                     : Fmt(Metric(*it->second, key))) +
               " |";
        }
        s += "\n";
      }
      return s + "\n";
    };
    md += table("O3D (%) by view setting", "O3D");
    md += table("Axis-angle error (deg)", "angle_deg");
    md += table("Position error (mm)", "position_mm");
  }
  // Datasets of one sweep group made in visibility bins: a metric per bin.
  std::map<std::string, std::vector<const lb::Table*>> groups;
  for (const lb::Table& t : m.tables) {
    if (t.visibility_bin && !t.dataset_group.empty()) groups[t.dataset_group].push_back(&t);
  }
  for (const auto& [group, tables] : groups) {
    for (const char* task : {"detection2d", "estimation3d"}) {
      const bool is2d = std::string(task) == "detection2d";
      std::vector<std::pair<double, double>> bins;
      std::vector<std::string> methods;
      std::map<std::pair<std::string, std::pair<double, double>>, double> value;
      for (const lb::Table* t : tables) {
        if (t->task != task) continue;
        if (std::find(bins.begin(), bins.end(), *t->visibility_bin) == bins.end())
          bins.push_back(*t->visibility_bin);
        for (const lb::Row& r : t->rows) {
          if (r.failed || (!is2d && !(r.view_count == 0 && r.view_ratio == 1))) continue;
          if (std::find(methods.begin(), methods.end(), r.method) == methods.end())
            methods.push_back(r.method);
          value[{r.method, *t->visibility_bin}] = Metric(r, is2d ? "AP_star" : "O3D");
        }
      }
      if (bins.size() < 2) continue;
      std::sort(bins.begin(), bins.end());
      std::sort(methods.begin(), methods.end());
      md += "\n## " + EscapeMd(group) + ": " + (is2d ? "AP*" : "O3D (all views)") +
            " against the dataset's visibility bin\n\n| method |";
      std::string sep = "|---|";
      for (const auto& b : bins) {
        char buf[48];
        std::snprintf(buf, sizeof buf, " [%.2g, %.2g] |", b.first, b.second);
        md += buf;
        sep += "---:|";
      }
      md += "\n" + sep + "\n";
      for (const std::string& me : methods) {
        md += "| " + EscapeMd(me) + " |";
        for (const auto& b : bins) {
          auto it = value.find({me, b});
          md += " " + (it == value.end() ? std::string("") : Fmt(it->second)) + " |";
        }
        md += "\n";
      }
    }
  }
  // Failures, with their messages.
  std::string failures;
  for (const lb::Table& t : m.tables) {
    for (const lb::Row& r : t.rows) {
      if (r.failed) {
        failures += "- " + r.entry->file.string() + ": " + EscapeMd(r.error) + "\n";
      }
    }
  }
  if (!failures.empty()) md += "\n## Failed cells\n\n" + failures;
  return md;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string CsvNumber(double v) {
  if (!std::isfinite(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Csv(const lb::Model& m) {
  std::string csv =
      "task,dataset,dataset_hash,method,views,status,AP_star,AP80,MR_star,MR80,"
      "APtheta_star,O3D,angle_deg,position_mm,estimable,failed,seconds,file,"
      "occbench_version,command\n";
  for (const lb::Table& t : m.tables) {
    for (const lb::Row& r : t.rows) {
      const ResultFile& res = r.entry->result;
      csv += CsvField(t.task) + "," + CsvField(t.title) + "," + t.dataset_hash + "," +
             CsvField(r.method) + "," + CsvField(r.views_label) + "," + res.status;
      for (const char* k : {"AP_star", "AP80", "MR_star", "MR80", "APtheta_star", "O3D",
                            "angle_deg", "position_mm", "estimable", "failed"}) {
        csv += "," + CsvNumber(Metric(r, k));
      }
      csv += "," + CsvNumber(r.seconds) + "," + CsvField(r.entry->file.string()) + "," +
             CsvField(res.occbench_version) + "," + CsvField(res.command) + "\n";
    }
  }
  return csv;
}

}  // namespace

LeaderboardTables BuildLeaderboard(const std::vector<LeaderboardEntry>& entries,
                                   const std::string& results_href) {
  const lb::Model m = lb::BuildModel(entries, results_href);
  return {Markdown(m), Csv(m), lb::RenderHtml(m)};
}

LeaderboardTables WriteLeaderboard(const fs::path& results, const fs::path& out) {
  const std::vector<LeaderboardEntry> entries = CollectResults(results);
  // The first folder of `out` that does not exist yet: removed again when
  // a write fails (a full disk), so that no partial output stays behind.
  std::error_code ec;
  fs::path made = out;
  while (!made.parent_path().empty() && made.parent_path() != made &&
         !fs::exists(made.parent_path(), ec)) {
    made = made.parent_path();
  }
  const bool existed = fs::exists(out, ec);
  fs::create_directories(out);
  try {
    // Links from index.html to the result files, relative when possible.
    std::string href = fs::absolute(results)
                           .lexically_normal()
                           .lexically_relative(fs::absolute(out).lexically_normal())
                           .generic_string();
    if (href.empty()) href = fs::absolute(results).generic_string();
    if (!href.empty() && href.back() != '/') href += "/";
    LeaderboardTables t = BuildLeaderboard(entries, href);
    WriteFileAtomic(out / "leaderboard.md", t.markdown);
    WriteFileAtomic(out / "leaderboard.csv", t.csv);
    WriteFileAtomic(out / "index.html", t.html);
    return t;
  } catch (...) {
    if (!existed) fs::remove_all(made, ec);
    throw;
  }
}

}  // namespace occ
