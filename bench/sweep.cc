// Sweep planning (cells and their chains of steps) and running (keys, cache,
// child processes, result files).
#include "bench/sweep.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include "bench/process.h"
#include "bench/result_file.h"
#include "dataset/atomic_io.h"
#include "dataset/sha256.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

// What `annotate` reads of a BOP dataset besides the image files it links:
// camera.json, models/ and the split's scene JSON files (sorted).
std::vector<std::string> BopInputs(const fs::path& bop, const std::string& split) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_regular_file(bop / "camera.json", ec)) out.push_back((bop / "camera.json").string());
  for (fs::directory_iterator it(bop / "models", ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file()) out.push_back(it->path().string());
  for (fs::directory_iterator it(bop / split, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_directory()) continue;
    for (const char* name : {"scene_camera.json", "scene_gt.json", "scene_gt_info.json"})
      if (fs::is_regular_file(it->path() / name)) out.push_back((it->path() / name).string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The generator config file of a dataset with an override: the preset or
// the config it names, with the override merged in when generated.
std::string OverrideConfig(const SweepDataset& d) {
  Json j;
  if (!d.preset.empty()) {
    j = d.override;
    j["preset"] = d.preset;
  } else {
    j = LoadJsonFile(d.config);
    j.merge_patch(d.override);
  }
  return j.dump(2) + "\n";
}

}  // namespace

void CheckSweepDatasets(
    const SweepConfig& config,
    const std::function<void(const Json& generator_config, const std::string& file)>& check) {
  std::vector<std::string> groups;
  for (const SweepDataset& d : config.datasets) {
    if (std::find(groups.begin(), groups.end(), d.group) != groups.end()) continue;
    groups.push_back(d.group);
    if (!d.bop.empty()) continue;  // annotated, not generated
    const std::string entry = "datasets[" + std::to_string(groups.size() - 1) + "]";
    Json j;
    if (!d.preset.empty()) {
      j = d.override.is_null() ? Json::object() : d.override;
      j["preset"] = d.preset;
    } else {
      j = LoadJsonFile(d.config);
      if (!d.override.is_null()) j.merge_patch(d.override);
    }
    try {
      check(j, d.preset.empty() ? d.config : config.file);
    } catch (const Error& e) {
      std::string field = entry;
      std::string message = e.message();
      if (!d.preset.empty() && e.field() == "preset") {
        field += ".preset";
      } else if (!d.preset.empty()) {
        field += ".override" + (e.field().empty() ? "" : "." + e.field());
      } else {
        field += ".config";
        message = (e.file().empty() ? "" : e.file() + ": ") +
                  (e.field().empty() ? "" : "field '" + e.field() + "': ") + e.message();
      }
      throw Error(e.kind(), config.file, field, message);
    }
  }
}

namespace {

Json DatasetParams(const SweepConfig& c, const SweepDataset& d) {
  Json p = {{"sweep", c.name},
            {"dataset_name", d.name},
            {"dataset_group", d.group},
            {"source", d.preset.empty() ? "config:" + d.config : "preset:" + d.preset},
            {"override", d.override.is_null() ? Json() : d.override},
            {"seed", d.seed ? Json(*d.seed) : Json()},
            {"visibility_bin",
             d.visibility ? Json::array({d.visibility->first, d.visibility->second}) : Json()}};
  return p;
}

std::string StepFileName(const std::string& id) {
  std::string s = id;
  for (char& c : s) c = c == '/' ? '.' : c;
  return s;
}

}  // namespace

SweepPlan PlanSweep(const SweepConfig& c, const fs::path& out) {
  SweepPlan plan;
  auto add = [&](SweepStep s) {
    const std::string id = s.id;
    plan.steps.emplace(id, std::move(s));
    plan.order.push_back(id);
    return id;
  };
  std::set<std::string> detectors(c.detectors.begin(), c.detectors.end());
  if (!c.estimators.empty()) detectors.insert(c.estimate_from.begin(), c.estimate_from.end());
  for (const SweepDataset& d : c.datasets) {
    const fs::path data = out / "data" / d.name;
    SweepStep g;
    g.id = "generate/" + d.name;
    g.kind = "generate";
    g.argv = {"generate"};
    if (!d.bop.empty()) {
      g.argv = {"annotate", "--bop", d.bop, "--split", d.bop_split};
      g.inputs = BopInputs(d.bop, d.bop_split);
    } else if (d.override.is_null()) {
      if (!d.preset.empty()) {
        g.argv.insert(g.argv.end(), {"--preset", d.preset});
      } else {
        g.argv.insert(g.argv.end(), {"--config", d.config});
        g.inputs.push_back(d.config);
      }
    } else {
      const fs::path cfg = out / "configs" / (d.name + ".json");
      plan.configs[cfg] = OverrideConfig(d);
      g.argv.insert(g.argv.end(), {"--config", cfg.string()});
      g.inputs.push_back(cfg.string());
    }
    if (d.seed) g.argv.insert(g.argv.end(), {"--seed", std::to_string(*d.seed)});
    if (d.visibility) {
      g.argv.insert(g.argv.end(), {"--visibility", ShortDecimal(d.visibility->first) + ":" +
                                                       ShortDecimal(d.visibility->second)});
    }
    g.argv.insert(g.argv.end(), {"--out", data.string(), "--force"});
    g.output = data;
    const std::string gen = add(g);
    const std::string manifest = (data / "MANIFEST.sha256").string();

    std::map<std::string, std::string> detect_step;
    for (const std::string& det : detectors) {
      SweepStep s;
      s.id = "detect/" + d.name + "/" + det;
      s.kind = "detect";
      s.output = out / "detections" / d.name / (det + ".json");
      s.argv = {"detect", "--data", data.string(), "--method", det, "--out", s.output.string()};
      s.after = {gen};
      s.inputs = {manifest};
      detect_step[det] = add(s);
    }
    for (const std::string& det : c.detectors) {
      SweepStep s;
      s.id = "score/" + d.name + "/detect/" + det;
      s.kind = "score";
      const fs::path dets = plan.steps.at(detect_step[det]).output;
      s.output = out / "scores" / d.name / ("detect-" + det + ".json");
      s.argv = {"score", "--data", data.string(), "--detections", dets.string()};
      if (c.visibility_bin_width > 0) {
        s.argv.insert(s.argv.end(),
                      {"--by", "visibility", "--bin-width", ShortDecimal(c.visibility_bin_width)});
      }
      s.argv.insert(s.argv.end(), {"--out", s.output.string()});
      s.after = {detect_step[det]};
      s.inputs = {manifest, dets.string()};
      const std::string score = add(s);
      SweepCell cell;
      cell.id = d.name + "/detect/" + det;
      cell.task = "detection2d";
      cell.dataset = d.name;
      cell.steps = {gen, detect_step[det], score};
      cell.params = DatasetParams(c, d);
      cell.params["detector"] = det;
      cell.result = out / "results" / d.name / ("detect-" + det + ".json");
      plan.cells.push_back(cell);
    }
    for (size_t k = 0; k < c.estimate_from.size(); ++k) {
      const std::string& from = c.estimate_from[k];
      // The first detector's cells keep a one-detector sweep's names.
      const std::string tag = k == 0 ? "" : from + "-";
      const std::string idtag = k == 0 ? "" : from + "/";
      // ellipse-cnn's detections carry no inst_id: oracle association.
      const std::string associate = !c.associate.empty()    ? c.associate
                                    : from == "ellipse-cnn" ? "gt"
                                                            : "";
      for (const std::string& est : c.estimators) {
        for (const ViewSetting& v : c.views) {
          const fs::path dets = plan.steps.at(detect_step[from]).output;
          SweepStep e;
          e.id = "estimate/" + d.name + "/" + idtag + est + "/" + v.id;
          e.kind = "estimate";
          e.output = out / "estimates" / d.name / (tag + est + "-" + v.id + ".json");
          e.argv = {"estimate", "--data", data.string(), "--detections", dets.string(),
                    "--method", est};
          if (v.views > 0) e.argv.insert(e.argv.end(), {"--views", std::to_string(v.views)});
          if (v.ratio > 0) e.argv.insert(e.argv.end(), {"--view-ratio", ShortDecimal(v.ratio)});
          if (!associate.empty()) e.argv.insert(e.argv.end(), {"--associate", associate});
          e.argv.insert(e.argv.end(), {"--out", e.output.string()});
          e.after = {detect_step[from]};
          e.inputs = {manifest, dets.string()};
          const std::string estimate = add(e);
          SweepStep s;
          s.id = "score/" + d.name + "/estimate/" + idtag + est + "/" + v.id;
          s.kind = "score";
          s.output = out / "scores" / d.name / ("estimate-" + tag + est + "-" + v.id + ".json");
          s.argv = {"score",           "--data", data.string(),    "--estimates",
                    e.output.string(), "--out",  s.output.string()};
          s.after = {estimate};
          s.inputs = {manifest, e.output.string()};
          const std::string score = add(s);
          SweepCell cell;
          cell.id = d.name + "/estimate/" + idtag + est + "/" + v.id;
          cell.task = "estimation3d";
          cell.dataset = d.name;
          cell.steps = {gen, detect_step[from], estimate, score};
          cell.params = DatasetParams(c, d);
          cell.params["detector"] = from;
          cell.params["estimator"] = est;
          cell.params["views"] = v.label;
          cell.params["view_count"] = v.views > 0 ? Json(v.views) : Json();
          cell.params["view_ratio"] = v.views > 0 ? Json() : Json(v.ratio > 0 ? v.ratio : 1.0);
          if (!associate.empty()) cell.params["associate"] = associate;
          cell.result = out / "results" / d.name / ("estimate-" + tag + est + "-" + v.id + ".json");
          plan.cells.push_back(cell);
        }
      }
    }
  }
  return plan;
}

namespace {

struct StepState {
  enum class Status { kPending, kSkipped, kRan, kFailed } status = Status::kPending;
  std::string key;
  double seconds = 0;  // when it last ran
  std::string error;
};

// The key of a step: its command, the bytes of its inputs, the version.
std::string StepKey(const SweepStep& s, const std::string& version) {
  Json j = {{"argv", s.argv}, {"version", version}};
  Json inputs = Json::object();
  for (const std::string& in : s.inputs) inputs[in] = Sha256FileHex(in);
  j["inputs"] = inputs;
  return Sha256Hex(j.dump());
}

// The sha256 of what a step wrote (a dataset: its MANIFEST.sha256), or ""
// when it is not there.
std::string OutputHash(const SweepStep& s) {
  const fs::path f = s.kind == "generate" ? s.output / "MANIFEST.sha256" : s.output;
  if (!fs::is_regular_file(f)) return "";
  return Sha256FileHex(f);
}

Json ReadCache(const fs::path& path) {
  try {
    if (!fs::exists(path)) return Json();
    return ParseJson(ReadFileBytes(path), path.string());
  } catch (const std::exception&) {
    return Json();  // unreadable: as if absent, the step reruns
  }
}

std::string Command(const SweepStep& s) {
  std::vector<std::string> argv = {"occbench"};
  argv.insert(argv.end(), s.argv.begin(), s.argv.end());
  return ShellCommand(argv);
}

class Progress {
 public:
  explicit Progress(bool on) : on_(on) {}
  void Show(int done, int total, const std::string& what) {
    if (!on_) return;
    std::fprintf(stderr, "\r\033[K[%d/%d steps] %s", done, total, what.c_str());
    std::fflush(stderr);
  }
  void Clear() {
    if (on_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  bool on_;
};

}  // namespace

SweepSummary RunSweep(const SweepConfig& config, const SweepOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const SweepPlan plan = PlanSweep(config, o.out);
  const std::set<std::string> only(o.datasets.begin(), o.datasets.end());
  for (const std::string& name : only) {
    bool found = false;
    for (const SweepDataset& d : config.datasets) found |= d.name == name;
    if (!found) throw BadInput(config.file, "--dataset", "no dataset named '" + name + "'");
  }
  auto wanted = [&](const std::string& dataset) { return only.empty() || only.count(dataset) > 0; };
  for (const auto& [path, text] : plan.configs) {
    const bool same = fs::exists(path) && ReadFileBytes(path) == text;
    if (!same) {
      fs::create_directories(path.parent_path());
      WriteFileAtomic(path, text);
    }  // unchanged files keep their bytes
  }
  const fs::path cache_dir = o.out / "cache", log_dir = o.out / "logs";
  fs::create_directories(cache_dir);
  std::set<std::string> needed;
  for (const SweepCell& c : plan.cells) {
    if (wanted(c.dataset)) needed.insert(c.steps.begin(), c.steps.end());
  }
  SweepSummary sum;
  std::map<std::string, StepState> state;
  Progress progress(o.progress);
  int done = 0;
  const int total = static_cast<int>(needed.size());
  for (const std::string& id : plan.order) {
    if (!needed.count(id)) continue;
    const SweepStep& s = plan.steps.at(id);
    StepState& st = state[id];
    progress.Show(done, total, id);
    for (const std::string& dep : s.after) {
      if (state[dep].status == StepState::Status::kFailed) {
        st.status = StepState::Status::kFailed;
        st.error = "needs " + dep + ", which failed";
      }
    }
    if (st.status == StepState::Status::kFailed) {
      ++done;
      continue;
    }
    const fs::path cache = cache_dir / (StepFileName(id) + ".json");
    const fs::path log = log_dir / (StepFileName(id) + ".log");
    st.key = StepKey(s, o.version);
    const Json cached = ReadCache(cache);
    // Skipped when made from the same inputs by the same code and still as
    // it was written (an output edited or removed since is made again).
    if (!o.force && cached.is_object() && cached.value("key", "") == st.key &&
        cached.value("output_sha256", "") == OutputHash(s)) {
      st.status = StepState::Status::kSkipped;
      st.seconds = cached.value("seconds", 0.0);
      ++sum.steps_skipped;
      ++done;
      continue;
    }
    std::error_code ec;
    fs::remove(cache, ec);  // a step interrupted now reruns next time
    std::vector<std::string> argv = s.argv;
    if (o.threads > 0 && s.kind != "score") {
      argv.insert(argv.end(), {"--threads", std::to_string(o.threads)});
    }
    fs::create_directories(s.output.parent_path());
    const ProcessResult r = RunProcess(o.exe, argv, log);
    st.seconds = r.seconds;
    if (r.exit_status != 0) {
      st.status = StepState::Status::kFailed;
      std::string tail = TailOfFile(log, 4);
      st.error = id + " exited with status " + std::to_string(r.exit_status) +
                 (tail.empty() ? "" : ": " + tail) + " (log: " + log.string() + ")";
      ++sum.steps_failed;
      progress.Clear();
      std::printf("failed  %s (%.1f s): see %s\n", id.c_str(), r.seconds, log.c_str());
    } else {
      st.status = StepState::Status::kRan;
      ++sum.steps_run;
      Json c = {{"key", st.key},
                {"seconds", r.seconds},
                {"command", Command(s)},
                {"output_sha256", OutputHash(s)}};
      WriteFileAtomic(cache, c.dump(2) + "\n");
      progress.Clear();
      std::printf("ran     %s (%.1f s)\n", id.c_str(), r.seconds);
    }
    std::fflush(stdout);
    ++done;
  }
  progress.Clear();

  for (const SweepCell& cell : plan.cells) {
    if (!wanted(cell.dataset)) continue;
    ++sum.cells;
    std::string command, error;
    bool rerun = !fs::exists(cell.result), failed = false;
    Json timing = Json::object();
    std::string cell_key;
    for (const std::string& id : cell.steps) {
      const SweepStep& s = plan.steps.at(id);
      const StepState& st = state.at(id);
      command += (command.empty() ? "" : " && ") + Command(s);
      cell_key += st.key;
      if (st.status == StepState::Status::kFailed) {
        failed = true;
        if (error.empty()) error = st.error;
      }
      if (st.status == StepState::Status::kRan) rerun = true;
      if (st.status != StepState::Status::kFailed) timing[s.kind + "_s"] = st.seconds;
    }
    ResultFile res;
    const fs::path manifest = o.out / "data" / cell.dataset / "MANIFEST.sha256";
    if (failed) {
      ++sum.cells_failed;
      sum.failed.push_back(cell.id + ": " + error);
      res.task = cell.task;
      res.method = cell.task == "detection2d" ? cell.params.value("detector", "")
                                              : cell.params.value("estimator", "");
      res.dataset = state.at(cell.steps[0]).status == StepState::Status::kFailed
                        ? ""
                        : Sha256FileHex(manifest);
      res.status = "failed";
      res.error = error;
      res.params = cell.params;
    } else {
      // Rewritten when a step ran, when missing, or when it was made by
      // other steps (its key differs).
      if (!rerun) {
        try {
          const ResultFile old = ReadResult(cell.result);
          rerun = old.extra.value("sweep_key", "") != Sha256Hex(cell_key) || old.status != "ok";
        } catch (const std::exception&) {
          rerun = true;
        }
      }
      if (!rerun) continue;
      res = ReadResult(plan.steps.at(cell.steps.back()).output);
      Json params = cell.params;
      params["score"] = res.params;
      res.params = params;
    }
    ++sum.cells_rerun;
    res.command = command;
    res.timing = timing;
    res.occbench_version = o.version;
    res.extra["cell"] = cell.id;
    res.extra["sweep_key"] = Sha256Hex(cell_key);
    res.extra["sweep_command"] =
        ShellCommand({"occbench", "sweep", "--config", config.source, "--out", o.out.string()});
    fs::create_directories(cell.result.parent_path());
    WriteResult(cell.result, res);
  }
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace occ
