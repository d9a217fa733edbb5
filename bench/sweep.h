// `occbench sweep` (SPEC section 4): a grid of generate, detect, estimate and
// score runs, one occbench-result/1 file per cell.
//
// A sweep config ("occbench-sweep/1", JSON) names
//   datasets    [{"name", "preset" | "config", "override" (a JSON merge patch
//               onto the preset or config), "seed" | "seeds" [..],
//               "visibility" [lo, hi] | "visibility_bins" [[lo, hi], ..]}
//               or {"name", "bop": PATH, "split": "test"}: a BOP dataset,
//               annotated (`occbench annotate`) instead of generated]
//               each seed and bin expands into its own dataset, named
//               NAME[-sSEED][-vLO-HI];
//   detectors   ["bbox", "maskfit", "ellipse-unc", "oracle-noise"]: a 2D cell
//               per dataset and detector;
//   estimators  ["bbox-plus", "ellipse-plus", "e-var", "evar-kl"] run on the
//               detections of "estimate_from" (a detector, or a list of
//               them; default "ellipse-unc", which every estimator can use),
//               a 3D cell per dataset, detector, estimator and view setting
//               (the first detector's cells keep the paths and ids of a
//               one-detector sweep; the others' carry the detector's name);
//   associate   "gt": the estimate steps run with --associate gt (oracle
//               association, for detectors that write no inst_id); absent:
//               association by inst_id, except for ellipse-cnn, whose
//               detections carry none and always go through --associate gt;
//   view_ratios [1, 0.5, 0.25] and views [3, 8, "all"]: the view settings;
//   visibility_bin_width  the 2D scores' visibility breakdown (0.1; 0: none).
//
// Every cell is a chain of steps (generate -> detect -> [estimate ->] score),
// each an `occbench` command run as its own process, as a user would run it.
// A step is skipped when its output exists and its key (the sha256 of its
// command, of the bytes of its inputs and of the occbench version) is the one
// recorded when it last ran, so a rerun redoes exactly the steps whose inputs
// or code changed. A cell's result file records the dataset hash, the
// parameters, the code version, the time of each step and the chain of
// commands that reproduces it; it is rewritten only when a step of its chain
// ran. A failed step fails the cells that need it (recorded with the step's
// message and log) and the sweep goes on.
//
// Output folder:
//   configs/DATASET.json        generator configs the sweep wrote
//   data/DATASET/               datasets
//   detections/DATASET/DET.json, estimates/DATASET/EST-SETTING.json
//   scores/...                  what `occbench score` wrote
//   results/DATASET/*.json      one result per cell (the leaderboard's input)
//   logs/STEP.log, cache/STEP.json
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dataset/json_util.h"

namespace occ {

inline constexpr char kSweepFormat[] = "occbench-sweep/1";

struct SweepDataset {
  std::string name;    // unique, used in paths
  std::string group;   // the entry's name before seed and bin expansion
  std::string preset;  // exactly one of preset and config
  std::string config;  // path, resolved against the sweep config's folder
  // Or a BOP dataset's folder (resolved likewise) and split: annotated by
  // `occbench annotate`, keyed by the bytes of its models and scene files.
  std::string bop, bop_split = "test";
  Json override;  // merge patch, or null
  std::optional<uint64_t> seed;
  std::optional<std::pair<double, double>> visibility;
};

struct ViewSetting {
  std::string id;     // in paths: "ratio-0.5", "views-8", "all"
  std::string label;  // in tables: "1/2", "K=8", "1"
  int views = 0;      // K, or 0
  double ratio = 0;   // R, or 0 (0 and 0: all views)
};

struct SweepConfig {
  std::string name;
  std::string file;    // where it came from, for messages
  std::string source;  // what --config takes to load it again
  std::vector<SweepDataset> datasets;
  std::vector<std::string> detectors;
  std::vector<std::string> estimators;
  std::vector<std::string> estimate_from = {"ellipse-unc"};
  std::string associate;  // "" (by inst_id) or "gt"
  std::vector<ViewSetting> views;
  double visibility_bin_width = 0.1;
};

// BadInput naming the file and the field.
SweepConfig ParseSweepConfig(const Json& j, const std::string& file,
                             const std::filesystem::path& base_dir);
// A file, or the name of a bundled config (paper, visibility, views, demo).
SweepConfig LoadSweepConfig(const std::string& name_or_path);

// Checks every generated dataset's generator config before a sweep starts
// (bench/ cannot read the generator's presets, SPEC section 1: the caller
// gives `check`, which resolves a config's JSON, `{"preset": NAME, ...}`
// included, and throws occ::Error naming its field). An error is rethrown
// naming the sweep config's file and the entry: `datasets[N].preset`,
// `datasets[N].override.FIELD` or `datasets[N].config` (with the config
// file's own field in the message). Each entry of the file is checked once,
// not once per seed or bin.
void CheckSweepDatasets(
    const SweepConfig& config,
    const std::function<void(const Json& generator_config, const std::string& file)>& check);

struct BundledSweep {
  std::string name, description, json;
};
const std::vector<BundledSweep>& BundledSweeps();

// One command of the plan.
struct SweepStep {
  std::string id;                   // "generate/duck", "detect/duck/bbox", ...
  std::string kind;                 // generate, detect, estimate, score
  std::vector<std::string> argv;    // without the program: {"generate", ...}
  std::vector<std::string> after;   // ids of the steps whose outputs it reads
  std::vector<std::string> inputs;  // files whose bytes enter its key
  std::filesystem::path output;     // file, or dataset folder
};

struct SweepCell {
  std::string id;                  // "duck/detect/bbox", "duck/estimate/evar-kl/ratio-0.5"
  std::string task;                // detection2d, estimation3d
  std::string dataset;             // SweepDataset::name
  std::vector<std::string> steps;  // chain, in order
  Json params;                     // what the cell varies
  std::filesystem::path result;    // results/...
};

struct SweepPlan {
  std::map<std::string, SweepStep> steps;
  std::vector<std::string> order;  // step ids, each after those it reads
  std::vector<SweepCell> cells;
  // Generator configs the sweep must write before running (path -> text).
  std::map<std::filesystem::path, std::string> configs;
};

SweepPlan PlanSweep(const SweepConfig& config, const std::filesystem::path& out);

struct SweepOptions {
  std::filesystem::path out;
  std::string exe;                    // the occbench executable that runs the steps
  std::string version;                // occbench version (enters every key)
  int threads = 0;                    // passed to the steps (never changes their bytes)
  bool force = false;                 // rerun every step
  bool progress = false;              // a progress line on stderr
  std::vector<std::string> datasets;  // run only these (empty: all)
};

struct SweepSummary {
  int cells = 0, cells_rerun = 0, cells_failed = 0;
  int steps_run = 0, steps_skipped = 0, steps_failed = 0;
  double seconds = 0;
  std::vector<std::string> failed;  // "cell: message"
};

SweepSummary RunSweep(const SweepConfig& config, const SweepOptions& options);

// Numbers in paths and labels: the shortest decimal that reads back as v
// ("0.5", "0.25"), and a view ratio as tables show it ("1", "1/2", "0.3").
std::string ShortDecimal(double v);
std::string RatioLabel(double ratio);

}  // namespace occ
