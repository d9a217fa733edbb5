// estimate and estimate-sweep (SPEC section 4): argument parsing and
// dispatch to estimator/run_estimator.h, the sweep's scores and tables from
// bench/score3d_report.h.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "apps/occbench/verbs.h"
#include "bench/score3d_report.h"
#include "dataset/atomic_io.h"
#include "estimator/run_estimator.h"
#include "util/error.h"

namespace occ::app {
namespace {

struct EstimateArgs {
  std::string data, detections, method, out, associate;
  int views = 0, threads = 0;
  double view_ratio = 0;
  unsigned long long view_seed = 0;
  bool view_seed_set = false;
};

struct SweepArgs {
  std::vector<std::string> data, detections;
  std::string out, associate;
  int views = 0, threads = 0;
};

int RunEstimate(const EstimateArgs& a) {
  EstimateOptions o;
  o.method = ParseEstimationMethodOption(a.method);
  o.views.views = a.views;
  o.views.view_ratio = a.view_ratio;
  if (a.view_seed_set) o.views.view_seed = a.view_seed;
  o.associate = a.associate;
  o.threads = a.threads;
  EstimateSummary s;
  const EstimatesFile f = RunEstimator(a.data, a.detections, o, &s);
  WriteEstimates(a.out, f);
  std::printf("%swrote %s: %s estimated %d of %d instances in %.3f s\n", s.association.c_str(),
              a.out.c_str(), ToString(o.method), s.estimated, s.tracks, s.seconds);
  return 0;
}

int RunEstimateSweepVerb(const SweepArgs& a) {
  EstimateSweepOptions o;
  o.data.assign(a.data.begin(), a.data.end());
  o.detections.assign(a.detections.begin(), a.detections.end());
  o.associate = a.associate;
  o.views = a.views;
  o.threads = a.threads;
  o.out = a.out;
  Tables3d tables;
  RunEstimateSweep(o, [&tables](const EstimateSweepStep& s) {
    std::fputs(tables
                   .Add(s.dataset, s.input.name, s.setting.label, ToString(s.method),
                        ScoreEstimates(s.file, s.input.scenes), s.seconds)
                   .c_str(),
               stderr);
  });
  const std::string text = tables.Format();
  std::cout << text;
  if (!a.out.empty()) {
    WriteFileAtomic(std::filesystem::path(a.out) / "tables3d.md", text);
  }
  return 0;
}

}  // namespace

void AddEstimateVerbs(CLI::App& app, VerbTable& verbs) {
  static EstimateArgs e;
  CLI::App* est = app.add_subcommand("estimate",
                                     "Multi-view ellipsoid estimation (known cameras, "
                                     "association by inst_id, or --associate gt)");
  est->add_option("--data", e.data, "Dataset folder")->required();
  est->add_option("--detections", e.detections, "Detections file")->required();
  est->add_option("--method", e.method, "bbox-plus, ellipse-plus, e-var, evar-kl")->required();
  // Given, 0 is refused as any other count below 1 (0 is only the default:
  // every view); the ratio likewise must be in (0, 1].
  auto* k = est->add_option("--views", e.views, "Keep K views spread evenly along each sequence")
                ->check(CLI::Range(1, 100000));
  auto* r =
      est->add_option("--view-ratio", e.view_ratio, "Keep round(R N) views spread evenly")
          ->check(CLI::Validator(
              [](std::string& v) {
                double q = 0;
                try {
                  q = std::stod(v);
                } catch (...) {
                }
                return q > 0 && q <= 1 ? std::string() : "a ratio in (0, 1] expected, got " + v;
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
  CLI::App* sw =
      app.add_subcommand("estimate-sweep",
                         "The four estimators over view ratios 1, 1/2, 1/4 (and K views) on one "
                         "or more datasets, printed as the paper's two 3D tables side by side");
  sw->add_option("--data", s.data, "Dataset folder (repeatable)")->required();
  sw->add_option("--detections", s.detections,
                 "Detections file per dataset (repeatable, same order)")
      ->required();
  sw->add_option("--views", s.views, "Also keep K views");
  sw->add_option("--associate", s.associate, "gt: oracle association (as estimate --associate gt)");
  sw->add_option("--threads", s.threads, "Worker threads (0: all cores)");
  sw->add_option("--out", s.out, "Folder for the estimates and tables3d.md");
  verbs[sw] = [] { return RunEstimateSweepVerb(s); };
}

}  // namespace occ::app
