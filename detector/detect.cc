#include "detector/detect.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <memory>

#include "dataset/estimates_file.h"
#include "dataset/manifest.h"
#include "detector/image_input.h"
#include "detector/oracle.h"
#include "util/error.h"
#include "util/threads.h"

namespace occ {
namespace {

struct ImageRef {
  int scene_id, im_id;
  const std::filesystem::path* dir;
  const SceneAnnotations* scene;
};

struct Dataset {
  std::map<int, std::filesystem::path> dirs;
  std::map<int, SceneAnnotations> scenes;
  std::vector<ImageRef> images;
};

Dataset LoadAnnotations(const std::filesystem::path& dir) {
  Dataset d;
  d.dirs = ListScenes(dir);
  for (const auto& [id, path] : d.dirs) d.scenes[id] = ReadSceneAnnotations(path);
  for (const auto& [id, s] : d.scenes) {
    for (const auto& [im, cam] : s.camera) {
      d.images.push_back({id, im, &d.dirs.at(id), &s});
    }
  }
  return d;
}

}  // namespace

DetectionsFile RunDetector(const std::filesystem::path& dir, const DetectOptions& o,
                           DetectSummary* summary) {
  if (!(o.noise >= 0) || !std::isfinite(o.noise)) {
    throw BadInput("", "--noise", "expected a finite scale >= 0");
  }
  if (!o.masks.empty() && !std::filesystem::is_directory(o.masks)) {
    throw BadInput(o.masks.string(), "--masks", "not a folder");
  }
  UncModel loaded;
  const UncModel* model = nullptr;
  if (o.method == Method::kEllipseUnc) {
    if (o.model.empty()) {
      model = &DefaultUncModel();
    } else {
      loaded = ReadModel(o.model);
      model = &loaded;
    }
  }
  DetectionsFile f;
  f.method = MethodName(o.method);
  f.dataset = DatasetHash(dir);
  const Dataset data = LoadAnnotations(dir);
  if (o.method == Method::kOracleNoise) {
    f.params["noise"] = o.noise;
    f.params["seed"] = o.seed;
  } else {
    f.params["masks"] = o.masks.empty() ? "mask_visib" : o.masks.string();
  }
  if (o.method == Method::kEllipseUnc) {
    f.params["model"] = o.model.empty() ? "bundled default" : o.model.string();
  }
  if (o.method == Method::kBbox || o.method == Method::kMaskfit) {
    f.params["score"] =
        "(free + 1) / (edges + 2): the share of the mask's boundary edges "
        "that are the object's own silhouette (not a nearer surface, not the "
        "image border)";
  }
  const ThreadLimit threads(o.threads);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<Detection>> per_image(data.images.size());
  std::vector<int> seen(data.images.size(), 0);
  tbb::enumerable_thread_specific<ImageInput> inputs;  // buffers per thread
  tbb::parallel_for(size_t(0), data.images.size(), [&](size_t i) {
    const ImageRef& ref = data.images[i];
    if (o.method == Method::kOracleNoise) {
      per_image[i] = OracleDetections(*ref.scene, ref.scene_id, ref.im_id, o.noise, o.seed);
      seen[i] = static_cast<int>(ref.scene->gt.at(ref.im_id).size());
      return;
    }
    ImageInput& in = inputs.local();
    LoadImageInput(*ref.dir, o.masks, *ref.scene, ref.scene_id, ref.im_id, &in);
    seen[i] = static_cast<int>(in.masks.size());
    for (int k = 0; k < static_cast<int>(in.masks.size()); ++k) {
      if (auto d = DetectInstance(in, k, o.method, model)) {
        per_image[i].push_back(*d);
      }
    }
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& v : per_image) {
    f.detections.insert(f.detections.end(), v.begin(), v.end());
  }
  if (summary) {
    summary->images = static_cast<int>(data.images.size());
    summary->instances = 0;
    for (int s : seen) summary->instances += s;
    summary->detections = static_cast<int>(f.detections.size());
    summary->seconds = seconds;
  }
  return f;
}

std::vector<TrainingSample> CollectTrainingSamples(const std::filesystem::path& dir, int threads) {
  const Dataset data = LoadAnnotations(dir);
  const ThreadLimit control(threads);
  std::vector<std::vector<TrainingSample>> per_image(data.images.size());
  tbb::parallel_for(size_t(0), data.images.size(), [&](size_t i) {
    const ImageRef& ref = data.images[i];
    const ImageInput in = LoadImageInput(*ref.dir, "", *ref.scene, ref.scene_id, ref.im_id);
    const auto& ells = ref.scene->gt_ellipse.at(ref.im_id);
    for (int k = 0; k < static_cast<int>(in.masks.size()); ++k) {
      const GtEllipse& ge = ells[in.masks[k].gt_index];
      if (!ge.ellipse) continue;
      const std::optional<FitResult> r = FitInstance(in, k);
      if (!r) continue;
      TrainingSample t;
      t.features = r->features;
      t.fit = r->offsets;
      t.q = r->q;
      t.gt_ellipse = *ge.ellipse;
      t.gt = OffsetsFromEllipse(*ge.ellipse, r->q);
      per_image[i].push_back(t);
    }
  });
  std::vector<TrainingSample> out;
  for (auto& v : per_image) out.insert(out.end(), v.begin(), v.end());
  return out;
}

}  // namespace occ
