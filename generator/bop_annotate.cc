// `annotate --bop`: the source read (ReadBopSource, narrowed to --targets'
// images and --objects' GTs), the models' MVEEs, then per scene the cameras
// and instances (bop_frames.cc) and per image the annotations
// (bop_image.cc), written through the DatasetWriter.
#include "generator/bop_annotate.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include "dataset/dataset_writer.h"
#include "dataset/layout.h"
#include "generator/bop_source.h"
#include "generator/internal/bop_annotate_internal.h"
#include "generator/progress.h"
#include "geometry/mvee.h"
#include "occbench/version.h"
#include "util/error.h"
#include "util/threads.h"

namespace occ {
namespace fs = std::filesystem;

namespace {

using bop_annotate::AnnotateImage;
using bop_annotate::FrameScene;
using bop_annotate::ImageOut;
using bop_annotate::Instance;
using bop_annotate::ModelData;
using bop_annotate::SceneFrames;
using bop_annotate::Transformed;

// Only the GTs (and models) of the given obj_ids; each kept GT remembers
// its index in the source (its mask files' name); scenes left without a GT
// are dropped.
void KeepObjects(const std::vector<int>& objects, BopSource* src) {
  const std::set<int> keep(objects.begin(), objects.end());
  std::set<int> known;
  for (const BopModel& m : src->models) known.insert(m.obj_id);
  for (const int o : keep)
    if (!known.count(o))
      throw BadInput((src->models_dir / kModelsInfoName).string(), "--objects",
                     "obj_id " + std::to_string(o) + " is not among the models");
  src->models.erase(std::remove_if(src->models.begin(), src->models.end(),
                                   [&](const BopModel& m) { return !keep.count(m.obj_id); }),
                    src->models.end());
  std::vector<BopScene> scenes;
  for (BopScene& scene : src->scenes) {
    bool any = false;
    for (auto& [im_id, im] : scene.images) {
      BopImage kept = im;
      kept.gts.clear();
      kept.masks.clear();
      kept.masks_visib.clear();
      kept.source_gt.clear();
      std::vector<GtInfo> infos;
      for (size_t g = 0; g < im.gts.size(); ++g) {
        if (!keep.count(im.gts[g].obj_id)) continue;
        kept.gts.push_back(im.gts[g]);
        kept.masks.push_back(im.masks[g]);
        kept.masks_visib.push_back(im.masks_visib[g]);
        kept.source_gt.push_back(im.source_gt[g]);
        if (scene.gt_info) infos.push_back(scene.gt_info->at(im_id)[g]);
      }
      if (scene.gt_info) (*scene.gt_info)[im_id] = infos;
      any |= !kept.gts.empty();
      im = std::move(kept);
    }
    if (any) scenes.push_back(std::move(scene));
  }
  if (scenes.empty())
    throw BadInput(src->split, "--objects", "no GT of these objects in the split");
  src->scenes = std::move(scenes);
}

std::vector<std::pair<int, int>> ReadTargetImages(const fs::path& path) {
  const std::vector<TestTarget> targets = DecodeTestTargets(ReadFileBytes(path), path.string());
  std::set<std::pair<int, int>> images;
  for (const TestTarget& t : targets) images.insert({t.scene_id, t.im_id});
  if (images.empty()) throw BadInput(path.string(), "", "lists no target");
  return {images.begin(), images.end()};
}

}  // namespace

AnnotateBopSummary AnnotateBop(const AnnotateBopOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const ThreadLimit limit(options.threads);
  if (options.models != "models" && options.models != "models_eval")
    throw BadInput("", "--models",
                   "expected models or models_eval, found \"" + ShortValue(options.models) + "\"");
  if (!(options.pose_tolerance_mm > 0))
    throw BadInput("", "--pose-tolerance-mm", "expected a positive number");
  const fs::path root = options.bop;
  std::vector<std::pair<int, int>> only;
  fs::path targets_path;
  if (!options.targets.empty()) {
    targets_path = options.targets;
    std::error_code ec;
    if (targets_path.is_relative() && !fs::exists(targets_path, ec))
      targets_path = root / targets_path;
    only = ReadTargetImages(targets_path);
  }
  BopSource src = ReadBopSource(root, options.split, options.models, only);
  if (!options.objects.empty()) KeepObjects(options.objects, &src);
  {
    std::error_code ec;
    const fs::path a = fs::weakly_canonical(root, ec), b = fs::weakly_canonical(options.out, ec);
    if (!ec && (a == b || std::mismatch(a.begin(), a.end(), b.begin(), b.end()).first == a.end()))
      throw BadInput(options.out, "--out",
                     "inside the BOP dataset, which annotate never writes into");
  }

  // Models: MVEEs, in parallel.
  std::map<int, ModelData> models;
  ModelsInfo models_info;
  {
    std::vector<ModelData> data(src.models.size());
    std::vector<ModelInfo> infos(src.models.size());
    tbb::parallel_for(size_t{0}, src.models.size(), [&](size_t k) {
      const BopModel& m = src.models[k];
      ModelInfo& mi = infos[k];
      try {
        mi.mvee = ComputeMvee(m.vertices).ellipsoid;
      } catch (const Error& e) {
        throw e.WithFile(m.ply.string());
      }
      mi.category = m.category;
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
      for (const Eigen::Vector3d& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
      mi.min = m.has_extent ? m.min : lo;
      mi.size = m.has_extent ? m.size : Eigen::Vector3d(hi - lo);
      mi.diameter = m.diameter;
      if (!(mi.diameter > 0)) {
        std::vector<Eigen::Vector3d> hull;
        for (int i : ConvexHullVertices(m.vertices)) hull.push_back(m.vertices[i]);
        double d2 = 0;
        for (size_t i = 0; i < hull.size(); ++i)
          for (size_t j = i + 1; j < hull.size(); ++j)
            d2 = std::max(d2, (hull[i] - hull[j]).squaredNorm());
        mi.diameter = std::sqrt(d2);
      }
      data[k].mvee = mi.mvee;
      data[k].radius = 0.25 * mi.diameter;
    });
    for (size_t k = 0; k < src.models.size(); ++k) {
      models[src.models[k].obj_id] = data[k];
      models_info[src.models[k].obj_id] = infos[k];
    }
  }
  for (const BopScene& s : src.scenes)
    for (const auto& [im_id, im] : s.images)
      for (size_t g = 0; g < im.gts.size(); ++g)
        if (!models.count(im.gts[g].obj_id))
          throw BadInput((s.dir / kSceneGtName).string(),
                         std::to_string(im_id) + "[" + std::to_string(g) + "].obj_id",
                         "obj_id " + std::to_string(im.gts[g].obj_id) + " is not in " +
                             (src.models_dir / kModelsInfoName).string());

  // Frames and instances (cheap), then the images (masks decoded) in
  // parallel; everything is checked before a folder appears.
  std::vector<SceneFrames> frames(src.scenes.size());
  tbb::parallel_for(size_t{0}, src.scenes.size(), [&](size_t k) {
    frames[k] = FrameScene(src.scenes[k], models, options.pose_tolerance_mm);
  });
  bool coco_from_masks = true;
  bool visibility_from_masks = false;
  int total_images = 0;
  for (const BopScene& s : src.scenes) {
    visibility_from_masks |= !s.gt_info;
    for (const auto& [im_id, im] : s.images) {
      ++total_images;
      for (const std::string& m : im.masks_visib) coco_from_masks &= !m.empty();
    }
  }

  DatasetWriter writer(options.out, options.force, options.split);
  Progress progress(options.progress, total_images, "annotate " + root.filename().string());
  AnnotateBopSummary summary;
  Json scenes_json = Json::object();
  int width = 0, height = 0;
  bool one_size = true;
  tbb::enumerable_thread_specific<PngScratch> png;  // the mask reader's, per thread
  for (size_t k = 0; k < src.scenes.size(); ++k) {
    const BopScene& scene = src.scenes[k];
    const SceneFrames& f = frames[k];
    std::vector<std::pair<int, const BopImage*>> images;
    for (const auto& [im_id, im] : scene.images) images.push_back({im_id, &im});
    std::vector<ImageOut> outs(images.size());
    tbb::parallel_for(size_t{0}, images.size(), [&](size_t i) {
      outs[i] = AnnotateImage(scene, images[i].first, *images[i].second, f, models, coco_from_masks,
                              &png.local());
    });
    // The image files, linked.
    const std::string scene_rel = SceneDir("", options.split, scene.scene_id).generic_string();
    SceneAnnotations ann;
    std::vector<CocoImage> coco_images;
    std::map<int, std::vector<CocoAnnotation>> coco;
    for (size_t i = 0; i < images.size(); ++i) {
      const int im_id = images[i].first;
      const BopImage& im = *images[i].second;
      auto place = [&](const std::string& rel) {
        if (!rel.empty()) writer.PlaceFile(scene.dir / rel, scene_rel + "/" + rel);
      };
      place(im.image);
      place(im.depth);
      // Masks under the GT's index in OUT's scene_gt.json.
      for (size_t g = 0; g < im.gts.size(); ++g) {
        const std::string name = "/" + Pad6(im_id) + "_" + Pad6(static_cast<int64_t>(g)) + ".png";
        if (!im.masks[g].empty())
          writer.PlaceFile(scene.dir / im.masks[g], scene_rel + "/mask" + name);
        if (!im.masks_visib[g].empty())
          writer.PlaceFile(scene.dir / im.masks_visib[g], scene_rel + "/mask_visib" + name);
      }
      ann.camera[im_id] = outs[i].camera;
      ann.gt[im_id] = outs[i].gts;
      ann.gt_info[im_id] = outs[i].infos;
      ann.gt_ellipse[im_id] = outs[i].ellipses;
      CocoImage ci;
      ci.file_name = scene_rel + "/" + im.image;
      ci.width = im.width;
      ci.height = im.height;
      ci.im_id = im_id;
      coco_images.push_back(ci);
      coco[im_id] = std::move(outs[i].coco);
      if (width == 0) width = im.width, height = im.height;
      one_size &= im.width == width && im.height == height;
      summary.gts += static_cast<int>(im.gts.size());
    }
    for (size_t i = 0; i < f.instances.size(); ++i) {
      const Instance& inst = f.instances[i];
      ann.ellipsoids.push_back(
          {static_cast<int>(i), inst.obj_id, Transformed(models.at(inst.obj_id).mvee, inst.m2w)});
    }
    writer.AddScene(scene.scene_id, ann, std::move(coco_images), std::move(coco));
    double worst = 0;
    for (const Instance& inst : f.instances) worst = std::max(worst, inst.disagreement);
    Json sj = {{"static", f.is_static},
               {"cameras", f.derived ? "derived" : "scene_camera"},
               {"images", static_cast<int>(images.size())},
               {"instances", static_cast<int>(f.instances.size())},
               {"worst_disagreement_mm", worst}};
    if (!f.note.empty()) sj["note"] = f.note;
    if (!f.no_camera.empty()) sj["images_without_camera"] = f.no_camera;
    scenes_json[std::to_string(scene.scene_id)] = sj;
    summary.worst_disagreement_mm = std::max(summary.worst_disagreement_mm, worst);
    summary.instances += static_cast<int>(f.instances.size());
    summary.static_scenes += f.is_static;
    summary.images += static_cast<int>(images.size());
    ++summary.scenes;
    progress.Add(static_cast<int>(images.size()));
  }
  progress.Finish();

  // Models: the chosen folder's files, models_info.json rewritten.
  std::error_code ec;
  auto place_folder = [&](const fs::path& from, const std::string& to) {
    std::vector<fs::path> files;
    for (fs::directory_iterator it(from, ec), end; !ec && it != end; it.increment(ec))
      if (it->is_regular_file() && it->path().filename() != kModelsInfoName) {
        // obj_NNNNNN.* of a model left out (--objects) stays out.
        const std::string name = it->path().filename().string();
        if (name.size() > 10 && name.compare(0, 4, "obj_") == 0 &&
            std::all_of(name.begin() + 4, name.begin() + 10, ::isdigit) &&
            !models.count(std::stoi(name.substr(4, 6))))
          continue;
        files.push_back(it->path());
      }
    std::sort(files.begin(), files.end());
    for (const fs::path& p : files) writer.PlaceFile(p, to + "/" + p.filename().string());
  };
  place_folder(src.models_dir, kModelsDirName);
  // models_eval/: models/ again, as in every occbench dataset (SPEC section
  // 3); a BOP dataset's own remeshed models_eval/ is not carried over.
  writer.SetModelsInfo(models_info);
  // The dataset's camera: the source's camera.json, else the first image's.
  if (src.camera) {
    writer.SetCamera(*src.camera);
  } else {
    const BopImage& im = src.scenes.front().images.begin()->second;
    writer.SetCamera(CameraInfoFromK(im.K, im.width, im.height, im.depth_scale));
  }
  std::vector<CocoCategory> categories;
  for (const auto& [obj_id, mi] : models_info)
    categories.push_back({obj_id, "obj_" + Pad6(obj_id), mi.category});
  const std::string name = fs::weakly_canonical(root, ec).filename().string();
  writer.SetCocoHeader(
      categories, {{"description",
                    "occbench annotation of the BOP dataset " + name + " (" + options.split + ")"},
                   {"occbench_version", OCCBENCH_VERSION_STRING},
                   {"ellipse_convention",
                    "[cx, cy, a, b, theta] in occbench pixel-centre coordinates (pixel "
                    "(u, v) at integer u, v); add 0.5 to cx, cy for COCO's pixel-edge "
                    "coordinates"}});
  DatasetInfo dinfo;
  dinfo.config = {{"name", name}, {"split", options.split}};
  if (one_size) dinfo.config["width"] = width, dinfo.config["height"] = height;
  dinfo.occbench_version = OCCBENCH_VERSION_STRING;
  dinfo.source = {
      {"kind", "bop"},
      {"name", name},
      {"split", options.split},
      {"models", options.models},
      {"targets", targets_path.empty() ? Json(nullptr) : Json(targets_path.filename().string())},
      {"objects", options.objects.empty() ? Json(nullptr) : Json(options.objects)},
      {"pose_tolerance_mm", options.pose_tolerance_mm},
      {"instance_matching", "MVEE centres within a quarter of the model's diameter"},
      {"visibility", visibility_from_masks ? "masks" : "scene_gt_info"},
      {"coco_segmentation", coco_from_masks ? "mask_visib" : "bbox_visib"},
      {"mvee", "of the PLY vertices of " + options.models + "/ (mm)"},
      {"worst_disagreement_mm", summary.worst_disagreement_mm},
      {"scenes", scenes_json}};
  writer.SetDatasetInfo(dinfo);
  summary.dataset_hash = writer.Finish();
  writer.Commit();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace occ
