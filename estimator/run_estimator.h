// Running the bundled estimators over a dataset's detections (SPEC section
// 4: `estimate`, and `estimate-sweep`): the dataset and the detections file
// are read and checked once, each detection is given its instance
// (associate.h), the tracks of the kept views are built (tracks.h) and every
// track is estimated (estimator.h). Tracks run in parallel (TBB);
// the output bytes never depend on the thread count.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dataset/detections_file.h"
#include "dataset/estimates_file.h"
#include "dataset/scene_io.h"
#include "estimator/associate.h"
#include "estimator/estimator.h"
#include "estimator/view_selection.h"

namespace occ {

// --method: "bbox-plus", "ellipse-plus", "e-var" or "evar-kl"; BadInput
// naming --method otherwise.
EstimationMethod ParseEstimationMethodOption(const std::string& name);

struct EstimateOptions {
  EstimationMethod method = EstimationMethod::kEVarKl;
  ViewSelection views;    // checked first: BadInput naming --views/--view-ratio
  std::string associate;  // "": by the detections' inst_id; "gt": oracle
  int threads = 0;        // 0: all cores
};

struct EstimateSummary {
  int tracks = 0;      // instances with detections in the kept views
  int estimated = 0;   // of those, estimated (the others failed, with a reason)
  double seconds = 0;  // estimation proper, after the files are read
  // With --associate gt, what the association did (AssociationNote); else "".
  std::string association;
};

// The estimates file of `method` for dataset `data` from the detections
// file `detections` (the dataset's hash; in params the detections file and
// its method, the view selection and the association).
// BadInput for bad options, an unreadable dataset or a detections file that
// does not match it. Scenes that dataset.json marks as not static are noted
// on stderr.
EstimatesFile RunEstimator(const std::filesystem::path& data,
                           const std::filesystem::path& detections, const EstimateOptions& options,
                           EstimateSummary* summary = nullptr);

// The parts of RunEstimator, for running many settings over one read.
//
// A dataset and a detections file read, checked against each other (BadInput
// naming the entry when they do not match) and associated.
struct EstimationInput {
  std::filesystem::path dir;
  std::string name;  // the dataset folder's name
  std::string hash;  // sha256 of its MANIFEST.sha256
  std::map<int, SceneAnnotations> scenes;
  int width = 0, height = 0;  // image size (0: unknown)
  std::string detections_path;
  DetectionsFile detections;      // each detection with its inst_id
  std::optional<Association> gt;  // --associate gt: the counts
};

EstimationInput LoadEstimationInput(const std::filesystem::path& data,
                                    const std::filesystem::path& detections,
                                    const std::string& associate);

// "oracle association (--associate gt): N detections matched ...\n", or ""
// without --associate gt.
std::string AssociationNote(const EstimationInput& input);

// One estimation over a loaded input: the estimates file, with the view
// selection and the association in params (not the detections' method).
EstimatesFile EstimateInput(const EstimationInput& input, EstimationMethod method,
                            const ViewSelection& views, EstimateSummary* summary = nullptr);

struct EstimateSweepOptions {
  // One detections file per dataset folder, in order (BadInput otherwise).
  std::vector<std::filesystem::path> data, detections;
  std::string associate;  // as EstimateOptions::associate
  int views = 0;          // > 0: a setting of K views besides the ratios
  int threads = 0;        // 0: all cores
  // When set: a folder for the estimates files, NAME_METHOD_SETTING.json
  // ('/' and '=' of the setting's label as '_').
  std::filesystem::path out;
};

// A column of the paper's tables: "1", "1/2", "1/4" (ratios), "K=6".
struct ViewSetting {
  std::string label;
  ViewSelection selection;
};

std::vector<ViewSetting> SweepViewSettings(int views);

// One estimation of the sweep, handed to the caller before its file is
// written.
struct EstimateSweepStep {
  size_t dataset;  // index in EstimateSweepOptions::data
  const EstimationInput& input;
  const ViewSetting& setting;
  EstimationMethod method;
  const EstimatesFile& file;
  double seconds;
};

// `estimate-sweep`: the four estimators over view ratios 1, 1/2, 1/4 (and K
// views) on one or more datasets, each dataset and detections file read
// once; datasets in order, then settings, then AllEstimationMethods(). With
// --associate gt, each dataset's association is noted on stderr. Scoring is
// not estimator/'s (SPEC section 1): the caller scores each estimation as it
// comes (bench/score3d_report.h makes the paper's tables of them).
void RunEstimateSweep(const EstimateSweepOptions& options,
                      const std::function<void(const EstimateSweepStep&)>& step);

}  // namespace occ
