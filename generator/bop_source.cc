#include "generator/bop_source.h"

#include <tbb/parallel_for.h>

#include <Eigen/SVD>
#include <fstream>
#include <regex>
#include <set>

#include "dataset/image_file.h"
#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "dataset/ply_read.h"
#include "util/error.h"

namespace occ {
namespace fs = std::filesystem;

namespace {

// The nearest rotation (SVD) of a matrix that is one up to BOP's rounding.
Eigen::Matrix3d ReadRotation(const JsonField& f) {
  const Eigen::Matrix3d R = f.Rotation(1e-3);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

// BOP fills unknown members with defaults; occbench needs K.
std::map<int, BopImage> ReadCameras(const fs::path& path) {
  const std::string file = path.string();
  const Json root = LoadJsonFile(path);
  std::map<int, BopImage> out;
  for (const auto& [im_id, f] : JsonField(root, file).IdMembers()) {
    BopImage im;
    const JsonField K = f["cam_K"];
    im.K = K.Matrix3();
    if (!(im.K(0, 0) > 0 && im.K(1, 1) > 0 && im.K(1, 0) == 0 && im.K(2, 0) == 0 &&
          im.K(2, 1) == 0 && im.K(2, 2) == 1))
      throw BadInput(file, K.path(),
                     "expected a pinhole K [fx, s, cx, 0, fy, cy, 0, 0, 1] with fx, fy > 0");
    if (const auto s = f.Find("depth_scale")) {
      im.depth_scale = s->Number();
      if (!(im.depth_scale > 0)) s->Fail("a positive number");
    }
    const auto R = f.Find("cam_R_w2c"), t = f.Find("cam_t_w2c");
    if (R && t) {
      im.has_pose = true;
      im.R_w2c = ReadRotation(*R);
      im.t_w2c = t->Vector<3>();
    } else if (R || t) {
      throw BadInput(file, f.path() + "." + (R ? "cam_t_w2c" : "cam_R_w2c"),
                     std::string("missing, though ") + (R ? "cam_R_w2c" : "cam_t_w2c") +
                         " is given (a camera pose needs both)");
    }
    out.emplace(im_id, im);
  }
  return out;
}

std::map<int, std::vector<GtPose>> ReadGts(const fs::path& path) {
  const std::string file = path.string();
  const Json root = LoadJsonFile(path);
  std::map<int, std::vector<GtPose>> out;
  for (const auto& [im_id, f] : JsonField(root, file).IdMembers()) {
    std::vector<GtPose>& list = out[im_id];
    for (size_t i = 0; i < f.Size(); ++i) {
      const JsonField g = f.At(i);
      GtPose p;
      p.obj_id = g["obj_id"].Int(1);
      p.R_m2c = ReadRotation(g["cam_R_m2c"]);
      p.t_m2c = g["cam_t_m2c"].Vector<3>();
      list.push_back(p);
    }
  }
  return out;
}

BopModel ReadModel(const fs::path& dir, int obj_id, const JsonField& info) {
  BopModel m;
  m.obj_id = obj_id;
  m.ply = dir / ("obj_" + Pad6(obj_id) + ".ply");
  std::error_code ec;
  if (!fs::is_regular_file(m.ply, ec))
    throw BadInput(m.ply.string(), "",
                   "missing: " + info.file() + " lists obj_id " + std::to_string(obj_id));
  m.vertices = ReadPlyVertices(m.ply);
  if (const auto c = info.Find("category")) m.category = c->String();
  if (m.category.empty()) m.category = "obj_" + Pad6(obj_id);
  if (const auto d = info.Find("diameter")) m.diameter = d->NumberIn(0, 1e9);
  const char* axes[] = {"x", "y", "z"};
  int found = 0;
  for (int a = 0; a < 3; ++a) {
    const auto lo = info.Find(std::string("min_") + axes[a]);
    const auto sz = info.Find(std::string("size_") + axes[a]);
    if (lo && sz) {
      m.min[a] = lo->Number();
      m.size[a] = sz->NumberIn(0, 1e9);
      ++found;
    }
  }
  m.has_extent = found == 3;
  return m;
}

}  // namespace

BopSource ReadBopSource(const fs::path& root, const std::string& split,
                        const std::string& models_folder,
                        const std::vector<std::pair<int, int>>& only) {
  std::error_code ec;
  BopSource src;
  src.root = root;
  src.split = split;
  if (!fs::is_directory(root, ec)) throw BadInput(root.string(), "--bop", "not a folder");
  const fs::path split_dir = root / split;
  if (!fs::is_directory(split_dir, ec))
    throw BadInput(split_dir.string(), "--split", "no such split folder in the BOP dataset");

  // Models.
  src.models_dir = root / models_folder;
  const fs::path info_path = src.models_dir / kModelsInfoName;
  if (!fs::is_regular_file(info_path, ec))
    throw BadInput(info_path.string(), "--models",
                   "missing: a BOP dataset's models folder holds models_info.json and "
                   "obj_NNNNNN.ply");
  const Json info = LoadJsonFile(info_path);
  std::vector<std::pair<int, JsonField>> ids = JsonField(info, info_path.string()).IdMembers();
  if (ids.empty()) throw BadInput(info_path.string(), "", "lists no model");
  src.models.resize(ids.size());
  tbb::parallel_for(size_t{0}, ids.size(), [&](size_t k) {
    src.models[k] = ReadModel(src.models_dir, ids[k].first, ids[k].second);
  });
  const fs::path camera_path = root / kCameraJsonName;
  if (fs::is_regular_file(camera_path, ec))
    src.camera = DecodeCameraInfo(ReadFileBytes(camera_path), camera_path.string());

  // Scenes.
  std::set<std::pair<int, int>> wanted(only.begin(), only.end());
  const std::regex scene_name("[0-9]{6,}");
  std::vector<fs::path> dirs;
  for (fs::directory_iterator it(split_dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_directory() && std::regex_match(it->path().filename().string(), scene_name))
      dirs.push_back(it->path());
  std::sort(dirs.begin(), dirs.end());
  for (const fs::path& dir : dirs) {
    BopScene scene;
    scene.scene_id = std::stoi(dir.filename().string());
    scene.dir = dir;
    if (!wanted.empty() && wanted.lower_bound({scene.scene_id, INT32_MIN}) ==
                               wanted.lower_bound({scene.scene_id + 1, INT32_MIN}))
      continue;
    const fs::path cam_path = dir / kSceneCameraName, gt_path = dir / kSceneGtName,
                   info_file = dir / kSceneGtInfoName;
    for (const fs::path& p : {cam_path, gt_path})
      if (!fs::is_regular_file(p, ec)) throw BadInput(p.string(), "", "missing");
    scene.images = ReadCameras(cam_path);
    std::map<int, std::vector<GtPose>> gts = ReadGts(gt_path);
    for (const auto& [im_id, list] : gts)
      if (!scene.images.count(im_id))
        throw BadInput(
            gt_path.string(), std::to_string(im_id),
            "image " + std::to_string(im_id) + " has GTs but no camera in " + cam_path.string());
    for (const auto& [im_id, im] : scene.images)
      if (!gts.count(im_id))
        throw BadInput(gt_path.string(), std::to_string(im_id),
                       "missing: " + cam_path.string() + " has image " + std::to_string(im_id) +
                           ", scene_gt.json does not");
    if (fs::is_regular_file(info_file, ec)) {
      scene.gt_info = ReadSceneGtInfo(info_file);
      for (const auto& [im_id, list] : gts) {
        auto it = scene.gt_info->find(im_id);
        if (it == scene.gt_info->end() || it->second.size() != list.size())
          throw BadInput(info_file.string(), std::to_string(im_id),
                         "expected " + std::to_string(list.size()) +
                             " entries, as scene_gt.json lists for this image");
      }
    }
    if (!wanted.empty())
      for (auto it = scene.images.begin(); it != scene.images.end();)
        it = wanted.count({scene.scene_id, it->first}) ? std::next(it) : scene.images.erase(it);
    std::vector<BopImage*> images;
    for (auto& [im_id, im] : scene.images) {
      im.gts = gts[im_id];
      images.push_back(&im);
    }
    std::vector<int> im_ids;
    for (const auto& [im_id, im] : scene.images) im_ids.push_back(im_id);
    tbb::parallel_for(size_t{0}, images.size(), [&](size_t k) {
      BopImage& im = *images[k];
      const std::string stem = Pad6(im_ids[k]);
      im.image = FindImageFile(dir, im_ids[k]);
      if (im.image.empty())
        throw BadInput((dir / "rgb" / (stem + ".png")).string(), "",
                       "missing: image " + std::to_string(im_ids[k]) +
                           " has no rgb/ or gray/ file (PNG or JPEG)");
      const std::pair<int, int> size = ImageFileSize(dir / im.image);
      im.width = size.first;
      im.height = size.second;
      im.depth = FindDepthFile(dir, im_ids[k]);
      for (size_t g = 0; g < im.gts.size(); ++g) {
        const std::string name = stem + "_" + Pad6(static_cast<int64_t>(g));
        im.masks.push_back(FindFileIn(dir, "mask", name, {".png"}));
        im.masks_visib.push_back(FindFileIn(dir, "mask_visib", name, {".png"}));
        im.source_gt.push_back(static_cast<int>(g));
      }
    });
    src.scenes.push_back(std::move(scene));
  }
  if (src.scenes.empty())
    throw BadInput(split_dir.string(), "",
                   wanted.empty() ? "no scene folders (SSSSSS/)"
                                  : "none of the targets' scenes is in this split");
  return src;
}

}  // namespace occ
