// estimate: multi-view ellipsoids from a detections file; estimate-sweep: the
// four methods over view ratios 1, 1/2, 1/4 (and K views) on one or more
// datasets, printed as the paper's two 3D tables; RunScoreEstimates behind
// `score --estimates`.
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/occbench/verbs.h"
#include "occbench/version.h"
#include "bench/result_file.h"
#include "bench/score3d.h"
#include "dataset/atomic_io.h"
#include "dataset/dataset_info.h"
#include "dataset/detections_file.h"
#include "dataset/estimates_file.h"
#include "dataset/manifest.h"
#include "estimator/associate.h"
#include "estimator/estimator.h"
#include "estimator/tracks.h"
#include "geometry/error.h"

namespace occ::app {
namespace {

struct LoadedDataset {
  std::string dir, name, hash;
  std::map<int, SceneAnnotations> scenes;
  int width = 0, height = 0;
};

LoadedDataset LoadDataset(const std::string& dir) {
  LoadedDataset d;
  d.dir = dir;
  d.hash = DatasetHash(dir);
  d.scenes = ReadAllScenes(dir);
  std::tie(d.width, d.height) = DatasetImageSize(dir);
  // A dataset annotated from BOP marks scenes that are not static (objects
  // moved, or no common world frame): say so for each.
  const std::filesystem::path info = std::filesystem::path(dir) / "dataset.json";
  if (std::filesystem::exists(info))
    for (const auto& [scene_id, note] : NonStaticScenes(ReadDatasetInfo(info)))
      std::fprintf(stderr,
                   "occbench: note: scene %d of %s is not static (%s): unusable for multi-view "
                   "estimation, its 3D results are not meaningful\n",
                   scene_id, dir.c_str(), note.c_str());
  d.name = std::filesystem::path(dir).filename().string();
  if (d.name.empty()) {
    d.name = std::filesystem::path(dir).parent_path().filename().string();
  }
  return d;
}

// The detections file, checked against the dataset (BadInput naming the
// entry when it does not match), each detection given its instance
// (estimator/associate.h: by inst_id, or with --associate gt by the GT).
struct LoadedDetections {
  DetectionsFile file;            // detections associated
  std::optional<Association> gt;  // --associate gt: the counts
};

LoadedDetections LoadDetections(const std::string& path, const LoadedDataset& d,
                                const std::string& associate) {
  LoadedDetections out;
  out.file = ReadDetections(path);
  ModelCategories categories;
  if (CarriesCategories(out.file)) categories = ReadModelCategories(d.dir);
  CheckDetectionsMatch(out.file, path, d.hash, d.scenes, &categories);
  const AssociationMode mode = associate.empty() ? AssociationMode::kInstId
                                                 : ParseAssociation(associate);
  Association a = AssociateDetections(out.file.detections, d.scenes, categories,
                                      mode, path);
  out.file.detections = std::move(a.detections);
  if (mode == AssociationMode::kGt) {
    a.detections.clear();
    out.gt = a;
  }
  return out;
}

// What --associate gt adds to an estimates file's params.
void AssociationParams(const LoadedDetections& l, Json* params) {
  if (!l.gt) return;
  (*params)["associate"] = "gt";
  (*params)["associate_min_iou"] = kAssociationMinIoU;
  (*params)["associated_detections"] = l.gt->matched;
  (*params)["unmatched_detections"] = l.gt->unmatched;
  (*params)["ignored_inst_ids"] = l.gt->ignored_inst_ids;
}

std::string AssociationLine(const LoadedDetections& l) {
  if (!l.gt) return "";
  return "oracle association (--associate gt): " +
         std::to_string(l.gt->matched) +
         " detections matched to GT instances, " +
         std::to_string(l.gt->unmatched) + " unmatched and dropped" +
         (l.gt->ignored_inst_ids ? " (the file's inst_ids, in " +
                                       std::to_string(l.gt->ignored_inst_ids) +
                                       " detections, ignored)"
                                 : "") +
         "\n";
}

struct EstimateArgs {
  std::string data, detections, method, out, associate;
  int views = 0, threads = 0;
  double view_ratio = 0;
  unsigned long long view_seed = 0;
  bool view_seed_set = false;
};

ViewSelection Selection(int views, double ratio, std::optional<uint64_t> seed) {
  ViewSelection s;
  s.views = views;
  s.view_ratio = ratio;
  s.view_seed = seed;
  if (const std::string p = s.Problem(); !p.empty()) {
    throw BadInput("", "--views/--view-ratio", p);
  }
  return s;
}

EstimationMethod Method(const std::string& name) {
  const std::optional<EstimationMethod> m = ParseEstimationMethod(name);
  if (!m) {
    throw BadInput("", "--method",
                   "expected bbox-plus, ellipse-plus, e-var or evar-kl, got '" +
                       name + "'");
  }
  return *m;
}

struct RunSummary {
  EstimatesFile file;
  double seconds = 0;
  int tracks = 0, ok = 0;
};

RunSummary RunEstimation(const LoadedDataset& d,
                         const std::vector<Detection>& dets,
                         const std::string& det_path, EstimationMethod method,
                         const ViewSelection& sel) {
  const auto t0 = std::chrono::steady_clock::now();
  const TrackSet ts =
      BuildTracks(dets, d.scenes, sel, method, d.width, d.height, det_path);
  const std::vector<EstimateOutcome> outs = EstimateAll(method, ts.tracks);
  RunSummary r;
  r.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  EstimatesFile& f = r.file;
  f.method = ToString(method);
  f.dataset = d.hash;
  f.params = {{"detections", det_path},
              {"views", sel.views},
              {"view_ratio", sel.view_ratio},
              {"view_seed", sel.view_seed ? Json(*sel.view_seed) : Json()},
              {"unassociated_detections", ts.unassociated}};
  f.views = ts.views;
  for (size_t i = 0; i < outs.size(); ++i) {
    const Track& t = ts.tracks[i];
    if (outs[i].ok) {
      f.estimates.push_back({t.scene_id, t.inst_id, t.obj_id, outs[i].ellipsoid,
                             outs[i].views_used});
    } else {
      f.failed.push_back({t.scene_id, t.inst_id, t.obj_id, outs[i].reason,
                          outs[i].views_used});
    }
  }
  r.tracks = static_cast<int>(outs.size());
  r.ok = static_cast<int>(f.estimates.size());
  return r;
}

std::unique_ptr<tbb::global_control> Threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(
      tbb::global_control::max_allowed_parallelism, threads);
}

int RunEstimate(const EstimateArgs& a) {
  const EstimationMethod method = Method(a.method);
  const ViewSelection sel = Selection(
      a.views, a.view_ratio,
      a.view_seed_set ? std::optional<uint64_t>(a.view_seed) : std::nullopt);
  const auto limit = Threads(a.threads);
  const LoadedDataset d = LoadDataset(a.data);
  const LoadedDetections loaded = LoadDetections(a.detections, d, a.associate);
  const DetectionsFile& dets = loaded.file;
  std::fputs(AssociationLine(loaded).c_str(), stdout);
  RunSummary r = RunEstimation(d, dets.detections, a.detections, method, sel);
  r.file.params["detections_method"] = dets.method;
  AssociationParams(loaded, &r.file.params);
  WriteEstimates(a.out, r.file);
  std::printf("wrote %s: %s estimated %d of %d instances in %.3f s\n",
              a.out.c_str(), ToString(method), r.ok, r.tracks, r.seconds);
  return 0;
}

// Tables I and II of the paper: rows the methods, columns dataset x setting.
struct Cell {
  double O3D = 0, angle = 0, pos = 0;
  int estimable = 0, estimated = 0, failed = 0;
};

struct SweepArgs {
  std::vector<std::string> data, detections;
  std::string out, associate;
  int views = 0, threads = 0;
};

std::string Fmt(double v) {  // one decimal, as the paper's tables
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

int RunSweep(const SweepArgs& a) {
  if (a.data.empty() || a.data.size() != a.detections.size()) {
    throw BadInput("", "--data/--detections",
                   "give one --detections file per --data folder, in order");
  }
  const auto limit = Threads(a.threads);
  struct Setting {
    std::string label;
    ViewSelection sel;
  };
  std::vector<Setting> settings = {{"1", {}}, {"1/2", {}}, {"1/4", {}}};
  settings[1].sel.view_ratio = 0.5;
  settings[2].sel.view_ratio = 0.25;
  if (a.views > 0) {
    settings.push_back({"K=" + std::to_string(a.views), {}});
    settings.back().sel.views = a.views;
  }
  const std::vector<EstimationMethod> methods = AllEstimationMethods();
  // cells[dataset][setting][method]
  std::vector<std::vector<std::vector<Cell>>> cells;
  std::vector<std::string> names;
  if (!a.out.empty()) std::filesystem::create_directories(a.out);
  for (size_t di = 0; di < a.data.size(); ++di) {
    const LoadedDataset d = LoadDataset(a.data[di]);
    names.push_back(d.name);
    const LoadedDetections loaded =
        LoadDetections(a.detections[di], d, a.associate);
    if (loaded.gt) {
      std::fputs((d.name + ": " + AssociationLine(loaded)).c_str(), stderr);
    }
    const std::vector<Detection>& dets = loaded.file.detections;
    cells.emplace_back();
    for (const Setting& s : settings) {
      cells.back().emplace_back();
      for (EstimationMethod m : methods) {
        RunSummary r = RunEstimation(d, dets, a.detections[di], m, s.sel);
        AssociationParams(loaded, &r.file.params);
        const Score3d sc = ScoreEstimates(r.file, d.scenes);
        cells.back().back().push_back({sc.O3D, sc.angle_deg, sc.position_mm,
                                       sc.estimable, sc.estimated, sc.failed});
        std::fprintf(stderr,
                     "%s %s views %s: O3D %.2f (%d estimable, %d "
                     "failed) in %.3f s\n",
                     d.name.c_str(), ToString(m), s.label.c_str(), sc.O3D,
                     sc.estimable, sc.failed, r.seconds);
        if (!a.out.empty()) {
          std::string label = s.label;
          for (char& c : label) c = (c == '/' || c == '=') ? '_' : c;
          WriteEstimates(
              std::filesystem::path(a.out) /
                  (d.name + "_" + ToString(m) + "_" + label + ".json"),
              r.file);
        }
      }
    }
  }
  // Table I: O3D; Table II: axis-angle and position errors.
  std::string t1 = "Average O3D (%)\n\n| method |", sep = "|---|";
  for (const std::string& n : names) {
    for (const Setting& s : settings) {
      t1 += " " + n + " " + s.label + " |";
      sep += "---:|";
    }
  }
  t1 += "\n" + sep + "\n";
  std::string t2 = "Average axis-angle error (deg) / position error (mm)\n\n"
                   "| method |",
              sep2 = "|---|";
  for (const std::string& n : names) {
    for (const char* metric : {"angle", "pos"}) {
      for (const Setting& s : settings) {
        t2 += " " + n + " " + metric + " " + s.label + " |";
        sep2 += "---:|";
      }
    }
  }
  t2 += "\n" + sep2 + "\n";
  for (size_t m = 0; m < methods.size(); ++m) {
    t1 += std::string("| ") + ToString(methods[m]) + " |";
    t2 += std::string("| ") + ToString(methods[m]) + " |";
    for (size_t di = 0; di < names.size(); ++di) {
      for (size_t s = 0; s < settings.size(); ++s) {
        const Cell& c = cells[di][s][m];
        t1 += " " + (c.estimable ? Fmt(c.O3D) : "-") + " |";
      }
      for (size_t s = 0; s < settings.size(); ++s) {
        const Cell& c = cells[di][s][m];
        t2 += " " + (c.estimated ? Fmt(c.angle) : "-") + " |";
      }
      for (size_t s = 0; s < settings.size(); ++s) {
        const Cell& c = cells[di][s][m];
        t2 += " " + (c.estimated ? Fmt(c.pos) : "-") + " |";
      }
    }
    t1 += "\n";
    t2 += "\n";
  }
  std::string counts = "\nEstimable instances / failed per setting:";
  for (size_t di = 0; di < names.size(); ++di) {
    for (size_t s = 0; s < settings.size(); ++s) {
      counts += " " + names[di] + " " + settings[s].label + ": " +
                std::to_string(cells[di][s][0].estimable) + " (failed";
      for (size_t m = 0; m < methods.size(); ++m) {
        counts += " " + std::to_string(cells[di][s][m].failed);
      }
      counts += ")";
    }
  }
  const std::string tables = t1 + "\n" + t2 + counts + "\n";
  std::cout << tables;
  if (!a.out.empty()) {
    WriteFileAtomic(std::filesystem::path(a.out) / "tables3d.md", tables);
  }
  return 0;
}

}  // namespace

int RunScoreEstimates(const std::string& data, const std::string& estimates,
                      const std::string& out, const std::string& command) {
  const LoadedDataset d = LoadDataset(data);
  const EstimatesFile f = ReadEstimates(estimates);
  CheckEstimatesMatch(f, estimates, d.hash, d.scenes);
  const Score3d s = ScoreEstimates(f, d.scenes);
  ResultFile result;
  result.task = "estimation3d";
  result.method = f.method;
  result.dataset = d.hash;
  result.params = {{"estimates", estimates},
                   {"estimation", f.params},
                   {"min_views", kMinEstimableViews},
                   {"min_visib_fract", kMinEstimableVisibility}};
  result.metrics = MetricsJson(s);
  result.extra = {{"per_instance", PerInstanceJson(s)}};
  result.command = command;
  result.occbench_version = OCCBENCH_VERSION;
  WriteResult(out, result);
  std::printf(
      "%s: O3D %.2f, angle %.2f deg, position %.2f mm over %d "
      "estimable instances (%d failed)\n",
      f.method.c_str(), s.O3D, s.angle_deg, s.position_mm, s.estimable,
      s.failed);
  return 0;
}

void AddEstimateVerbs(CLI::App& app, VerbTable& verbs) {
  static EstimateArgs e;
  CLI::App* est =
      app.add_subcommand("estimate",
                         "Multi-view ellipsoid estimation (known cameras, "
                         "association by inst_id, or --associate gt)");
  est->add_option("--data", e.data, "Dataset folder")->required();
  est->add_option("--detections", e.detections, "Detections file")->required();
  est->add_option("--method", e.method,
                  "bbox-plus, ellipse-plus, e-var, evar-kl")
      ->required();
  // Given, 0 is refused as any other count below 1 (0 is only the default:
  // every view); the ratio likewise must be in (0, 1].
  auto* k = est->add_option("--views", e.views,
                            "Keep K views spread evenly along each sequence")
                ->check(CLI::Range(1, 100000));
  auto* r = est->add_option("--view-ratio", e.view_ratio,
                            "Keep round(R N) views spread evenly")
                ->check(CLI::Validator(
                    [](std::string& v) {
                      double q = 0;
                      try {
                        q = std::stod(v);
                      } catch (...) {
                      }
                      return q > 0 && q <= 1 ? std::string()
                                             : "a ratio in (0, 1] expected, got " + v;
                    },
                    "RATIO in (0, 1]"));
  k->excludes(r);
  est->add_option("--view-seed", e.view_seed,
                  "With --views or --view-ratio: draw the kept views at random "
                  "with this seed instead of spreading them evenly")
      ->check(SeedValidator())
      ->each([](const std::string&) { e.view_seed_set = true; });
  est->add_option("--associate", e.associate,
                  "gt: oracle association (for detections without inst_id; "
                  "inst_ids in the file are ignored): per image, each "
                  "detection matched one to one to a GT instance of its "
                  "category (or obj_id) by ellipse IoU >= 0.5, best first; "
                  "the unmatched are dropped and counted");
  est->add_option("--threads", e.threads, "Worker threads (0: all cores)");
  est->add_option("--out", e.out, "Estimates file")->required();
  verbs[est] = [] { return RunEstimate(e); };

  static SweepArgs s;
  CLI::App* sw = app.add_subcommand(
      "estimate-sweep",
      "The four estimators over view ratios 1, 1/2, 1/4 (and K views) on one "
      "or more datasets, printed as the paper's two 3D tables side by side");
  sw->add_option("--data", s.data, "Dataset folder (repeatable)")->required();
  sw->add_option("--detections", s.detections,
                 "Detections file per dataset (repeatable, same order)")
      ->required();
  sw->add_option("--views", s.views, "Also keep K views");
  sw->add_option("--associate", s.associate,
                 "gt: oracle association (as estimate --associate gt)");
  sw->add_option("--threads", s.threads, "Worker threads (0: all cores)");
  sw->add_option("--out", s.out, "Folder for the estimates and tables3d.md");
  verbs[sw] = [] { return RunSweep(s); };
}

}  // namespace occ::app
