#include "estimator/run_estimator.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include "dataset/dataset_info.h"
#include "dataset/manifest.h"
#include "dataset/models.h"
#include "estimator/tracks.h"
#include "util/error.h"
#include "util/threads.h"

namespace occ {
namespace {

// What --associate gt adds to an estimates file's params.
void AssociationParams(const EstimationInput& in, Json* params) {
  if (!in.gt) return;
  (*params)["associate"] = "gt";
  (*params)["associate_min_iou"] = kAssociationMinIoU;
  (*params)["associated_detections"] = in.gt->matched;
  (*params)["unmatched_detections"] = in.gt->unmatched;
  (*params)["ignored_inst_ids"] = in.gt->ignored_inst_ids;
}

}  // namespace

EstimationMethod ParseEstimationMethodOption(const std::string& name) {
  const std::optional<EstimationMethod> m = ParseEstimationMethod(name);
  if (!m) {
    throw BadInput("", "--method",
                   "expected bbox-plus, ellipse-plus, e-var or evar-kl, got '" + name + "'");
  }
  return *m;
}

EstimationInput LoadEstimationInput(const std::filesystem::path& data,
                                    const std::filesystem::path& detections,
                                    const std::string& associate) {
  EstimationInput in;
  in.dir = data;
  in.hash = DatasetHash(data);
  in.scenes = ReadAllScenes(data);
  std::tie(in.width, in.height) = DatasetImageSize(data);
  std::fputs(NonStaticSceneNotes(data).c_str(), stderr);
  in.name = data.filename().string();
  if (in.name.empty()) in.name = data.parent_path().filename().string();

  in.detections_path = detections.string();
  in.detections = ReadDetections(detections);
  ModelCategories categories;
  if (CarriesCategories(in.detections)) categories = ReadModelCategories(data);
  CheckDetectionsMatch(in.detections, in.detections_path, in.hash, in.scenes, &categories);
  const AssociationMode mode =
      associate.empty() ? AssociationMode::kInstId : ParseAssociation(associate);
  Association a = AssociateDetections(in.detections.detections, in.scenes, categories, mode,
                                      in.detections_path);
  in.detections.detections = std::move(a.detections);
  if (mode == AssociationMode::kGt) {
    a.detections.clear();
    in.gt = a;
  }
  return in;
}

std::string AssociationNote(const EstimationInput& in) {
  if (!in.gt) return "";
  return "oracle association (--associate gt): " + std::to_string(in.gt->matched) +
         " detections matched to GT instances, " + std::to_string(in.gt->unmatched) +
         " unmatched and dropped" +
         (in.gt->ignored_inst_ids
              ? " (the file's inst_ids, in " + std::to_string(in.gt->ignored_inst_ids) +
                    " detections, ignored)"
              : "") +
         "\n";
}

EstimatesFile EstimateInput(const EstimationInput& in, EstimationMethod method,
                            const ViewSelection& sel, EstimateSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  const TrackSet ts = BuildTracks(in.detections.detections, in.scenes, sel, method, in.width,
                                  in.height, in.detections_path);
  const std::vector<EstimateOutcome> outs = EstimateAll(method, ts.tracks);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EstimatesFile f;
  f.method = ToString(method);
  f.dataset = in.hash;
  f.params = {{"detections", in.detections_path},
              {"views", sel.views},
              {"view_ratio", sel.view_ratio},
              {"view_seed", sel.view_seed ? Json(*sel.view_seed) : Json()},
              {"unassociated_detections", ts.unassociated}};
  AssociationParams(in, &f.params);
  f.views = ts.views;
  for (size_t i = 0; i < outs.size(); ++i) {
    const Track& t = ts.tracks[i];
    if (outs[i].ok) {
      f.estimates.push_back(
          {t.scene_id, t.inst_id, t.obj_id, outs[i].ellipsoid, outs[i].views_used});
    } else {
      f.failed.push_back({t.scene_id, t.inst_id, t.obj_id, outs[i].reason, outs[i].views_used});
    }
  }
  if (summary) {
    summary->tracks = static_cast<int>(outs.size());
    summary->estimated = static_cast<int>(f.estimates.size());
    summary->seconds = seconds;
    summary->association = AssociationNote(in);
  }
  return f;
}

EstimatesFile RunEstimator(const std::filesystem::path& data,
                           const std::filesystem::path& detections, const EstimateOptions& o,
                           EstimateSummary* summary) {
  if (const std::string p = o.views.Problem(); !p.empty()) {
    throw BadInput("", "--views/--view-ratio", p);
  }
  const ThreadLimit threads(o.threads);
  const EstimationInput in = LoadEstimationInput(data, detections, o.associate);
  EstimatesFile f = EstimateInput(in, o.method, o.views, summary);
  f.params["detections_method"] = in.detections.method;
  return f;
}

std::vector<ViewSetting> SweepViewSettings(int views) {
  std::vector<ViewSetting> settings = {{"1", {}}, {"1/2", {}}, {"1/4", {}}};
  settings[1].selection.view_ratio = 0.5;
  settings[2].selection.view_ratio = 0.25;
  if (views > 0) {
    settings.push_back({"K=" + std::to_string(views), {}});
    settings.back().selection.views = views;
  }
  return settings;
}

void RunEstimateSweep(const EstimateSweepOptions& o,
                      const std::function<void(const EstimateSweepStep&)>& step) {
  if (o.data.empty() || o.data.size() != o.detections.size()) {
    throw BadInput("", "--data/--detections",
                   "give one --detections file per --data folder, in order");
  }
  const ThreadLimit threads(o.threads);
  const std::vector<ViewSetting> settings = SweepViewSettings(o.views);
  const std::vector<EstimationMethod> methods = AllEstimationMethods();
  if (!o.out.empty()) std::filesystem::create_directories(o.out);
  for (size_t di = 0; di < o.data.size(); ++di) {
    const EstimationInput in = LoadEstimationInput(o.data[di], o.detections[di], o.associate);
    if (in.gt) {
      std::fputs((in.name + ": " + AssociationNote(in)).c_str(), stderr);
    }
    for (const ViewSetting& s : settings) {
      for (EstimationMethod m : methods) {
        EstimateSummary summary;
        const EstimatesFile f = EstimateInput(in, m, s.selection, &summary);
        step({di, in, s, m, f, summary.seconds});
        if (!o.out.empty()) {
          std::string label = s.label;
          for (char& c : label) c = (c == '/' || c == '=') ? '_' : c;
          WriteEstimates(o.out / (in.name + "_" + ToString(m) + "_" + label + ".json"), f);
        }
      }
    }
  }
}

}  // namespace occ
