#include "generator/bop_annotate.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include "dataset/dataset_writer.h"
#include "dataset/layout.h"
#include "dataset/png_io.h"
#include "generator/annotate.h"
#include "generator/bop_source.h"
#include "generator/progress.h"
#include "geometry/mvee.h"
#include "geometry/offsets.h"
#include "occbench/version.h"
#include "util/error.h"

namespace occ {
namespace fs = std::filesystem;

namespace {

// A rigid motion x_b = R x_a + t.
struct Rigid {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Rigid operator*(const Rigid& o) const { return {R * o.R, R * o.t + t}; }
  Rigid Inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return R * x + t; }
};

Ellipsoid Transformed(const Ellipsoid& e, const Rigid& T) {
  Ellipsoid out = e;
  out.center = T(e.center);
  out.R = T.R * e.R;
  return Canonical(out);
}

struct ModelData {
  Ellipsoid mvee;     // model frame, mm
  double radius = 0;  // matching radius: a quarter of the diameter
};

struct Instance {
  int obj_id = 1;
  Rigid m2w;                 // first sighting
  Eigen::Vector3d centre_w;  // its MVEE centre in the world
  double disagreement = 0;   // mm
  int first_im = 0;
};

// One scene's cameras and instances.
struct SceneFrames {
  std::map<int, Rigid> w2c;              // by im_id
  std::map<int, std::vector<int>> inst;  // by im_id: per GT, inst_id
  std::vector<Instance> instances;
  bool derived = false;
  bool is_static = true;
  std::string note;
  // Derived cameras: images with no GT to place their camera by (after
  // --objects); their camera is written as the world's, which it is not.
  std::vector<int> no_camera;
};

Rigid GtPoseRigid(const GtPose& g) { return {g.R_m2c, g.t_m2c}; }

// Matches the GTs of one image (camera w2c) to instances: per GT the inst_id
// or -1. Nearest first, one to one, within each model's radius.
std::vector<int> MatchGts(const std::vector<GtPose>& gts, const Rigid& w2c,
                          const std::vector<Instance>& instances,
                          const std::map<int, ModelData>& models, double* residual) {
  struct Pair {
    double d;
    size_t g;
    int k;
  };
  const Rigid c2w = w2c.Inverse();
  std::vector<Pair> pairs;
  for (size_t g = 0; g < gts.size(); ++g) {
    const ModelData& m = models.at(gts[g].obj_id);
    const Eigen::Vector3d c = c2w(GtPoseRigid(gts[g])(m.mvee.center));
    for (size_t k = 0; k < instances.size(); ++k) {
      if (instances[k].obj_id != gts[g].obj_id) continue;
      const double d = (instances[k].centre_w - c).norm();
      if (d <= m.radius) pairs.push_back({d, g, static_cast<int>(k)});
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> out(gts.size(), -1);
  std::vector<char> used(instances.size(), 0);
  double sum = 0;
  for (const Pair& p : pairs) {
    if (out[p.g] >= 0 || used[p.k]) continue;
    out[p.g] = p.k;
    used[p.k] = 1;
    sum += p.d;
  }
  if (residual) *residual = sum;
  return out;
}

// The rigid motion mapping points a onto b (least squares, Kabsch), or
// nullopt when they do not fix one (fewer than 3, or collinear).
std::optional<Rigid> Kabsch(const std::vector<Eigen::Vector3d>& a,
                            const std::vector<Eigen::Vector3d>& b) {
  if (a.size() < 3) return std::nullopt;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) ca += a[i], cb += b[i];
  ca /= double(a.size());
  cb /= double(b.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(1) > 1e-6 * std::max(sv(0), 1e-300))) return std::nullopt;
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  Rigid T;
  T.R = svd.matrixV() * D * svd.matrixU().transpose();
  T.t = cb - T.R * ca;
  return T;
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

// Cameras and instances of one scene (see the header).
SceneFrames FrameScene(const BopScene& scene, const std::map<int, ModelData>& models,
                       double tolerance_mm) {
  SceneFrames f;
  const std::string cam_file = (scene.dir / kSceneCameraName).string();
  int with_pose = 0;
  for (const auto& [im_id, im] : scene.images) with_pose += im.has_pose;
  if (with_pose != 0 && with_pose != static_cast<int>(scene.images.size())) {
    for (const auto& [im_id, im] : scene.images)
      if (!im.has_pose)
        throw BadInput(cam_file, std::to_string(im_id) + ".cam_R_w2c",
                       "missing, though other images of the scene have one (give every "
                       "image's camera pose or none)");
  }
  f.derived = with_pose == 0;
  std::map<int, int> most_per_image;  // obj_id -> most GTs in one image
  for (const auto& [im_id, im] : scene.images) {
    std::map<int, int> n;
    for (const GtPose& g : im.gts) ++n[g.obj_id];
    for (const auto& [obj, c] : n) most_per_image[obj] = std::max(most_per_image[obj], c);
  }
  bool first = true;
  for (const auto& [im_id, im] : scene.images) {
    Rigid w2c;
    if (!f.derived) {
      w2c = {im.R_w2c, im.t_w2c};
    } else if (!first) {
      // Proposals: each GT paired with each instance of its obj_id.
      int best_count = 0;
      double best_residual = 0;
      std::vector<int> best_match;
      for (const GtPose& g : im.gts) {
        const Rigid m2c = GtPoseRigid(g);
        for (const Instance& k : f.instances) {
          if (k.obj_id != g.obj_id) continue;
          const Rigid proposal = m2c * k.m2w.Inverse();
          double residual = 0;
          const std::vector<int> match = MatchGts(im.gts, proposal, f.instances, models, &residual);
          const int count = static_cast<int>(
              std::count_if(match.begin(), match.end(), [](int v) { return v >= 0; }));
          if (count > best_count ||
              (count == best_count && count > 0 && residual < best_residual)) {
            best_count = count;
            best_residual = residual;
            best_match = match;
            w2c = proposal;
          }
        }
      }
      if (best_count == 0) {
        if (im.gts.empty()) f.no_camera.push_back(im_id);
        if (!im.gts.empty()) {
          f.is_static = false;
          f.note = "image " + std::to_string(im_id) +
                   " shares no object with the earlier images: no common world frame";
          break;
        }
      } else {
        // Refit to every match.
        std::vector<Eigen::Vector3d> world, cam;
        Eigen::Matrix3d Rsum = Eigen::Matrix3d::Zero();
        Eigen::Vector3d tsum = Eigen::Vector3d::Zero();
        int n = 0;
        for (size_t g = 0; g < im.gts.size(); ++g) {
          if (best_match[g] < 0) continue;
          const Instance& k = f.instances[best_match[g]];
          const ModelData& m = models.at(k.obj_id);
          world.push_back(k.centre_w);
          cam.push_back(GtPoseRigid(im.gts[g])(m.mvee.center));
          const Rigid p = GtPoseRigid(im.gts[g]) * k.m2w.Inverse();
          Rsum += p.R;
          tsum += p.t;
          ++n;
        }
        if (const std::optional<Rigid> k = Kabsch(world, cam)) {
          w2c = *k;
        } else {
          w2c.R = NearestRotation(Rsum / n);
          w2c.t = tsum / n;
        }
      }
    }
    first = false;
    f.w2c[im_id] = w2c;
    // Instances of this image.
    const std::vector<int> match = MatchGts(im.gts, w2c, f.instances, models, nullptr);
    std::vector<int>& ids = f.inst[im_id];
    const Rigid c2w = w2c.Inverse();
    for (size_t g = 0; g < im.gts.size(); ++g) {
      const ModelData& m = models.at(im.gts[g].obj_id);
      const Rigid m2w = c2w * GtPoseRigid(im.gts[g]);
      if (match[g] >= 0) {
        Instance& k = f.instances[match[g]];
        k.disagreement = std::max(k.disagreement, (m2w(m.mvee.center) - k.centre_w).norm());
        ids.push_back(match[g]);
      } else {
        Instance k;
        k.obj_id = im.gts[g].obj_id;
        k.m2w = m2w;
        k.centre_w = m2w(m.mvee.center);
        k.first_im = im_id;
        ids.push_back(static_cast<int>(f.instances.size()));
        f.instances.push_back(k);
      }
    }
  }
  if (!f.is_static && f.derived) {
    // No common frame: every image its own world, every GT its own instance.
    f.w2c.clear();
    f.inst.clear();
    f.instances.clear();
    for (const auto& [im_id, im] : scene.images) {
      f.w2c[im_id] = Rigid();
      for (const GtPose& g : im.gts) {
        Instance k;
        k.obj_id = g.obj_id;
        k.m2w = GtPoseRigid(g);
        k.centre_w = k.m2w(models.at(g.obj_id).mvee.center);
        k.first_im = im_id;
        f.inst[im_id].push_back(static_cast<int>(f.instances.size()));
        f.instances.push_back(k);
      }
    }
    return f;
  }
  std::map<int, int> count;
  for (const Instance& k : f.instances) ++count[k.obj_id];
  for (const auto& [obj, c] : count)
    if (c > most_per_image[obj]) {
      f.is_static = false;
      f.note = "obj_id " + std::to_string(obj) + ": " + std::to_string(c) +
               " instances, but no image shows more than " + std::to_string(most_per_image[obj]) +
               " (an object moved)";
      break;
    }
  for (const Instance& k : f.instances)
    if (k.disagreement > tolerance_mm && f.is_static) {
      f.is_static = false;
      f.note = "an instance of obj_id " + std::to_string(k.obj_id) + " first seen in image " +
               std::to_string(k.first_im) + " moves by " + std::to_string(k.disagreement) +
               " mm (tolerance " + std::to_string(tolerance_mm) + " mm)";
    }
  return f;
}

// Pixel-centre box [x, y, x_max - x, y_max - y] of a mask, or kNoBox.
Box MaskBox(const ImageGray8& m, int64_t* count) {
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
  int64_t n = 0;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
      if (m.data[size_t(y) * m.width + x]) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
        ++n;
      }
  *count = n;
  if (x1 < 0) return kNoBox;
  return {x0, y0, x1 - x0, y1 - y0};
}

// EncodeRle of a mask whose set pixels all lie in box (BOP's pixel-centre
// [x, y, w, h]): the same counts, scanning only the box's columns and rows.
Rle EncodeRleInBox(const ImageGray8& m, const Box& box) {
  const int W = m.width, H = m.height;
  const int x0 = std::max(box[0], 0), x1 = std::min(box[0] + box[2], W - 1);
  const int y0 = std::max(box[1], 0), y1 = std::min(box[1] + box[3], H - 1);
  Rle rle{H, W, {}};
  uint8_t previous = 0;
  uint64_t run = uint64_t(x0) * H;  // the zero columns before the box
  for (int x = x0; x <= x1; ++x) {
    if (previous && y0 > 0) {  // zero rows above the box end a run of ones
      rle.counts.push_back(static_cast<uint32_t>(run));
      run = 0;
      previous = 0;
    }
    run += y0;
    for (int y = y0; y <= y1; ++y) {
      const uint8_t v = m.data[size_t(y) * W + x] ? 1 : 0;
      if (v != previous) {
        rle.counts.push_back(static_cast<uint32_t>(run));
        run = 0;
        previous = v;
      }
      ++run;
    }
    if (y1 < H - 1) {  // zero rows below the box
      if (previous) {
        rle.counts.push_back(static_cast<uint32_t>(run));
        run = 0;
        previous = 0;
      }
      run += H - 1 - y1;
    }
  }
  if (previous && x1 < W - 1) {
    rle.counts.push_back(static_cast<uint32_t>(run));
    run = 0;
    previous = 0;
  }
  run += uint64_t(W - 1 - x1) * H;  // the zero columns after it
  rle.counts.push_back(static_cast<uint32_t>(run));
  return rle;
}

// rows >= 0: only the first rows rows are read (the rest zero).
ImageGray8 ReadMask(const fs::path& path, int width, int height, int rows = -1) {
  ImageGray8 m = rows >= 0 ? ReadPngGray8Top(path, rows) : ReadPngGray8(path);
  if (m.width != width || m.height != height)
    throw BadInput(path.string(), "",
                   "a " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                       " mask for a " + std::to_string(width) + "x" + std::to_string(height) +
                       " image");
  return m;
}

// What one image contributes to the output.
struct ImageOut {
  ImageCamera camera;
  std::vector<GtPose> gts;
  std::vector<GtInfo> infos;
  std::vector<GtEllipse> ellipses;
  std::vector<CocoAnnotation> coco;
};

ImageOut AnnotateImage(const BopScene& scene, int im_id, const BopImage& im,
                       const SceneFrames& frames, const std::map<int, ModelData>& models,
                       bool coco_from_masks) {
  ImageOut out;
  const Rigid w2c = frames.w2c.at(im_id);
  out.camera.camera.K = im.K;
  out.camera.camera.R_w2c = w2c.R;
  out.camera.camera.t_w2c = w2c.t;
  out.camera.depth_scale = im.depth_scale;
  out.gts = im.gts;
  const std::vector<int>& inst = frames.inst.at(im_id);
  Camera in_camera;  // the camera frame as world: poses are m2c
  in_camera.K = im.K;
  for (size_t g = 0; g < im.gts.size(); ++g) {
    const ModelData& m = models.at(im.gts[g].obj_id);
    GtInfo info;
    ImageGray8 visib, amodal;
    const bool have_visib = !im.masks_visib[g].empty(), have_mask = !im.masks[g].empty();
    if (have_visib && !scene.gt_info)
      visib = ReadMask(scene.dir / im.masks_visib[g], im.width, im.height);
    if (scene.gt_info) {
      info = scene.gt_info->at(im_id)[g];
      // For the COCO region: the rows down to bbox_visib's last.
      const Box& bv = info.bbox_visib;
      if (have_visib && coco_from_masks && bv != kNoBox && info.px_count_visib > 0)
        visib = ReadMask(scene.dir / im.masks_visib[g], im.width, im.height, bv[1] + bv[3] + 1);
      // The amodal mask only where the silhouette leaves the image (its
      // in-image box is then not bbox_obj clipped, in general).
      const Box& o = info.bbox_obj;
      const bool inside = o != kNoBox && o[0] >= 0 && o[1] >= 0 && o[0] + o[2] < im.width &&
                          o[1] + o[3] < im.height;
      if (have_mask && !inside && o != kNoBox)
        amodal = ReadMask(scene.dir / im.masks[g], im.width, im.height);
    } else {
      if (have_mask) amodal = ReadMask(scene.dir / im.masks[g], im.width, im.height);
      const std::string need = (scene.dir / kSceneGtInfoName).string();
      if (!have_visib || !have_mask)
        throw BadInput(need, std::to_string(im_id) + "[" + std::to_string(g) + "]",
                       "missing: without scene_gt_info.json the visibility is computed from "
                       "mask/ and mask_visib/, and " +
                           std::string(!have_mask ? "mask/" : "mask_visib/") + Pad6(im_id) + "_" +
                           Pad6(static_cast<int64_t>(g)) + ".png is missing too");
      info.bbox_obj = MaskBox(amodal, &info.px_count_all);
      info.bbox_visib = MaskBox(visib, &info.px_count_visib);
      info.px_count_valid = info.px_count_all;
      info.visib_fract =
          info.px_count_all > 0 ? double(info.px_count_visib) / info.px_count_all : 0.0;
    }
    out.infos.push_back(info);
    out.ellipses.push_back(MakeGtEllipse(
        inst[g], info.visib_fract,
        ProjectEllipsoid(Transformed(m.mvee, GtPoseRigid(im.gts[g])), in_camera), info.bbox_visib));
    if (info.px_count_visib == 0 || info.bbox_visib == kNoBox) continue;
    // COCO, as generate writes it: boxes of whole pixels.
    CocoAnnotation a;
    a.category_id = im.gts[g].obj_id;
    const Box& b = info.bbox_visib;
    if (!visib.data.empty()) {
      a.segmentation = EncodeRleInBox(visib, b);
      // A mask with pixels outside bbox_visib (a dataset whose files
      // disagree): the whole mask.
      if (RleArea(a.segmentation) != info.px_count_visib) {
        visib = ReadMask(scene.dir / im.masks_visib[g], im.width, im.height);
        a.segmentation = EncodeRle(visib.data.data(), im.height, im.width);
      }
    } else {  // no mask_visib/: the visible box as the region
      std::vector<uint8_t> rect(size_t(im.width) * im.height, 0);
      for (int y = std::max(b[1], 0); y <= std::min(b[1] + b[3], im.height - 1); ++y)
        for (int x = std::max(b[0], 0); x <= std::min(b[0] + b[2], im.width - 1); ++x)
          rect[size_t(y) * im.width + x] = 1;
      a.segmentation = EncodeRle(rect.data(), im.height, im.width);
    }
    a.bbox = {b[0], b[1], b[2] + 1, b[3] + 1};
    // The amodal box of the in-image silhouette.
    Box obj = kNoBox;
    if (!amodal.data.empty()) {
      int64_t n = 0;
      obj = MaskBox(amodal, &n);
    } else if (info.bbox_obj != kNoBox) {
      const Box& o = info.bbox_obj;
      const int x0 = std::max(o[0], 0), y0 = std::max(o[1], 0);
      const int x1 = std::min(o[0] + o[2], im.width - 1), y1 = std::min(o[1] + o[3], im.height - 1);
      if (x1 >= x0 && y1 >= y0) obj = {x0, y0, x1 - x0, y1 - y0};
    }
    a.bbox_obj = obj == kNoBox ? Box{0, 0, 0, 0} : Box{obj[0], obj[1], obj[2] + 1, obj[3] + 1};
    a.ignore = info.visib_fract < kBop19VisibGtMin;
    a.ellipse = out.ellipses.back().ellipse;
    a.visib_fract = info.visib_fract;
    a.inst_id = inst[g];
    out.coco.push_back(std::move(a));
  }
  return out;
}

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
  const int threads =
      options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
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
  for (size_t k = 0; k < src.scenes.size(); ++k) {
    const BopScene& scene = src.scenes[k];
    const SceneFrames& f = frames[k];
    std::vector<std::pair<int, const BopImage*>> images;
    for (const auto& [im_id, im] : scene.images) images.push_back({im_id, &im});
    std::vector<ImageOut> outs(images.size());
    tbb::parallel_for(size_t{0}, images.size(), [&](size_t i) {
      outs[i] =
          AnnotateImage(scene, images[i].first, *images[i].second, f, models, coco_from_masks);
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
