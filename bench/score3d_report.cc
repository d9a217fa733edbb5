#include "bench/score3d_report.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>

#include "dataset/dataset_info.h"
#include "dataset/estimates_file.h"
#include "dataset/manifest.h"
#include "occbench/version.h"

namespace occ {
namespace {

std::string Fmt(double v) {  // one decimal, as the paper's tables
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// printf into a string of any length (a wild estimate's position error in mm
// can have many digits).
__attribute__((format(printf, 1, 2))) std::string Printf(const char* format, ...) {
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string out(n > 0 ? n : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, format, again);
  va_end(again);
  return out;
}

size_t IndexOf(std::vector<std::string>* keys, const std::string& key) {
  const auto it = std::find(keys->begin(), keys->end(), key);
  if (it != keys->end()) return it - keys->begin();
  keys->push_back(key);
  return keys->size() - 1;
}

}  // namespace

EstimationScoreRun ScoreEstimatesFile(const std::filesystem::path& data,
                                      const std::filesystem::path& estimates) {
  EstimationScoreRun run;
  run.dataset = DatasetHash(data);
  const std::map<int, SceneAnnotations> scenes = ReadAllScenes(data);
  std::fputs(NonStaticSceneNotes(data).c_str(), stderr);
  const EstimatesFile f = ReadEstimates(estimates);
  CheckEstimatesMatch(f, estimates.string(), run.dataset, scenes);
  run.method = f.method;
  run.estimation = f.params;
  run.score = ScoreEstimates(f, scenes);
  return run;
}

ResultFile EstimationResult(const EstimationScoreRun& run, const std::string& estimates_path,
                            const std::string& command) {
  ResultFile r;
  r.task = "estimation3d";
  r.method = run.method;
  r.dataset = run.dataset;
  r.params = {{"estimates", estimates_path},
              {"estimation", run.estimation},
              {"min_views", kMinEstimableViews},
              {"min_visib_fract", kMinEstimableVisibility}};
  r.metrics = MetricsJson(run.score);
  r.extra = {{"per_instance", PerInstanceJson(run.score)}};
  r.command = command;
  r.occbench_version = OCCBENCH_VERSION_STRING;
  return r;
}

std::string FormatEstimationLine(const EstimationScoreRun& run) {
  const Score3d& s = run.score;
  return run.method + Printf(
                          ": O3D %.2f, angle %.2f deg, position %.2f mm over %d "
                          "estimable instances (%d failed)\n",
                          s.O3D, s.angle_deg, s.position_mm, s.estimable, s.failed);
}

std::string Tables3d::Add(size_t index, const std::string& dataset, const std::string& setting,
                          const std::string& method, const Score3d& s, double seconds) {
  if (datasets_.size() <= index) datasets_.resize(index + 1);
  datasets_[index] = dataset;
  cells_[{index, IndexOf(&settings_, setting), IndexOf(&methods_, method)}] = {
      s.O3D, s.angle_deg, s.position_mm, s.estimable, s.estimated, s.failed};
  return dataset + " " + method + " views " + setting +
         Printf(": O3D %.2f (%d estimable, %d failed) in %.3f s\n", s.O3D, s.estimable, s.failed,
                seconds);
}

const Tables3d::Cell& Tables3d::At(size_t d, size_t s, size_t m) const {
  static const Cell none;
  const auto it = cells_.find({d, s, m});
  return it == cells_.end() ? none : it->second;
}

std::string Tables3d::Format() const {
  // Table I: O3D; Table II: axis-angle and position errors.
  std::string t1 = "Average O3D (%)\n\n| method |", sep = "|---|";
  for (const std::string& n : datasets_) {
    for (const std::string& s : settings_) {
      t1 += " " + n + " " + s + " |";
      sep += "---:|";
    }
  }
  t1 += "\n" + sep + "\n";
  std::string t2 = "Average axis-angle error (deg) / position error (mm)\n\n"
                   "| method |",
              sep2 = "|---|";
  for (const std::string& n : datasets_) {
    for (const char* metric : {"angle", "pos"}) {
      for (const std::string& s : settings_) {
        t2 += " " + n + " " + metric + " " + s + " |";
        sep2 += "---:|";
      }
    }
  }
  t2 += "\n" + sep2 + "\n";
  for (size_t m = 0; m < methods_.size(); ++m) {
    t1 += "| " + methods_[m] + " |";
    t2 += "| " + methods_[m] + " |";
    for (size_t d = 0; d < datasets_.size(); ++d) {
      for (size_t s = 0; s < settings_.size(); ++s) {
        const Cell& c = At(d, s, m);
        t1 += " " + (c.estimable ? Fmt(c.O3D) : "-") + " |";
      }
      for (size_t s = 0; s < settings_.size(); ++s) {
        const Cell& c = At(d, s, m);
        t2 += " " + (c.estimated ? Fmt(c.angle) : "-") + " |";
      }
      for (size_t s = 0; s < settings_.size(); ++s) {
        const Cell& c = At(d, s, m);
        t2 += " " + (c.estimated ? Fmt(c.pos) : "-") + " |";
      }
    }
    t1 += "\n";
    t2 += "\n";
  }
  std::string counts = "\nEstimable instances / failed per setting:";
  for (size_t d = 0; d < datasets_.size(); ++d) {
    for (size_t s = 0; s < settings_.size(); ++s) {
      counts += " " + datasets_[d] + " " + settings_[s] + ": " +
                std::to_string(At(d, s, 0).estimable) + " (failed";
      for (size_t m = 0; m < methods_.size(); ++m) {
        counts += " " + std::to_string(At(d, s, m).failed);
      }
      counts += ")";
    }
  }
  return t1 + "\n" + t2 + counts + "\n";
}

}  // namespace occ
