// The COCO export's part of VerifyDataset (dataset/verify.h).
#include <map>
#include <set>
#include <utility>

#include "dataset/bop_dataset.h"
#include "dataset/coco.h"
#include "dataset/image_file.h"
#include "dataset/internal/verify_internal.h"
#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "dataset/verify.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

namespace {

using verify_internal::Add;
using verify_internal::BoxText;

std::string Pair(int64_t a, int64_t b) {
  return "(" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

// One category per model: id = obj_id, supercategory its category.
void CheckCocoCategories(const JsonField& f, const fs::path& path, const ModelsInfo& models,
                         std::vector<VerifyProblem>& p) {
  const JsonField cats = f["categories"];
  std::set<int> listed;
  for (size_t i = 0; i < cats.Size(); ++i) {
    const JsonField c = cats.At(i);
    const int id = c["id"].Int();
    auto m = models.find(id);
    if (m == models.end()) {
      Add(p, path, c.path() + ".id",
          "expected an obj_id of models_info.json, found " + std::to_string(id));
      continue;
    }
    if (!listed.insert(id).second) {
      Add(p, path, c.path() + ".id",
          "expected each obj_id once, found " + std::to_string(id) + " again");
    }
    const std::string super = c["supercategory"].String();
    if (super != m->second.category) {
      Add(p, path, c.path() + ".supercategory",
          "expected \"" + m->second.category + "\" (obj_id " + std::to_string(id) +
              "'s category in models_info.json), found \"" + super + "\"");
    }
  }
  for (const auto& [obj_id, m] : models) {
    if (!listed.count(obj_id)) {
      Add(p, path, "categories",
          "expected a category with id " + std::to_string(obj_id) +
              " (models_info.json), found none");
    }
  }
}

void CheckCocoFile(const fs::path& path, const std::string& split,
                   const std::map<int, SceneAnnotations>& scenes, std::pair<int, int> size,
                   std::vector<VerifyProblem>& p, const ModelsInfo* models) {
  const Json json = LoadJsonFile(path);
  const fs::path root = path.parent_path().parent_path();  // ROOT/coco/instances_SPLIT.json
  const JsonField f(json, path.string());
  if (models) CheckCocoCategories(f, path, *models, p);
  // Images: one per image of the split, named and sized as on disk.
  std::map<int64_t, std::pair<int, int>> by_id;  // -> (scene, im)
  const JsonField images = f["images"];
  for (size_t i = 0; i < images.Size(); ++i) {
    const JsonField im = images.At(i);
    const int scene_id = im["scene_id"].Int(0);
    const int im_id = im["im_id"].Int(0);
    const int64_t id = im["id"].Integer();
    const std::string field = im.path();
    auto s = scenes.find(scene_id);
    if (s == scenes.end() || !s->second.gt_info.count(im_id)) {
      Add(p, path, field,
          "expected an image of the dataset, found (scene_id, im_id) " + Pair(scene_id, im_id));
      continue;
    }
    if (id != CocoImageId(scene_id, im_id)) {
      Add(p, path, field + ".id",
          "expected " + std::to_string(CocoImageId(scene_id, im_id)) +
              " (scene_id * 10^6 + im_id), found " + std::to_string(id));
    }
    if (!by_id.emplace(id, std::make_pair(scene_id, im_id)).second) {
      Add(p, path, field + ".id", "expected each image once, found it again");
    }
    std::string name = RgbPath(SceneDir("", split, scene_id), im_id).generic_string();
    std::error_code ec;
    if (!fs::exists(root / name, ec)) {
      // An annotated dataset keeps its source's image file (JPEG, gray/);
      // a generated one missing its PNG is reported by the image check.
      const fs::path scene = SceneDir("", split, scene_id);
      const std::string found = FindImageFile(root / scene, im_id);
      if (!found.empty()) name = (scene / found).generic_string();
    }
    if (im["file_name"].String() != name) {
      Add(p, path, field + ".file_name",
          "expected \"" + name + "\", found \"" + im["file_name"].String() + "\"");
    }
    const int w = im["width"].Int(), h = im["height"].Int();
    if (size.first > 0 && (w != size.first || h != size.second)) {
      Add(p, path, field + ".width",
          "expected " + std::to_string(size.first) + "x" + std::to_string(size.second) +
              ", found " + std::to_string(w) + "x" + std::to_string(h));
    }
  }
  std::set<std::pair<int, int>> listed;
  for (const auto& entry : by_id) listed.insert(entry.second);
  for (const auto& [scene_id, s] : scenes) {
    for (const auto& entry : s.gt_info) {
      if (!listed.count({scene_id, entry.first})) {
        Add(p, path, "images",
            "expected an entry for (scene_id, im_id) " + Pair(scene_id, entry.first) +
                ", found none");
      }
    }
  }
  // Annotations: one per GT with visible pixels, agreeing with
  // scene_gt_info.json (COCO boxes cover whole pixels: w + 1, h + 1).
  std::set<std::tuple<int, int, int>> seen;  // (scene, im, inst)
  const JsonField anns = f["annotations"];
  for (size_t i = 0; i < anns.Size(); ++i) {
    const JsonField a = anns.At(i);
    const std::string field = a.path();
    auto im = by_id.find(a["image_id"].Integer());
    if (im == by_id.end()) {
      Add(p, path, field + ".image_id", "expected the id of a listed image");
      continue;
    }
    const auto [scene_id, im_id] = im->second;
    const SceneAnnotations& s = scenes.at(scene_id);
    const int inst = a["inst_id"].Int();
    const auto& ells = s.gt_ellipse.at(im_id);
    size_t g = 0;
    while (g < ells.size() && ells[g].inst_id != inst) ++g;
    if (g == ells.size()) {
      Add(p, path, field + ".inst_id",
          "expected an instance of image " + Pair(scene_id, im_id) + ", found " +
              std::to_string(inst));
      continue;
    }
    if (!seen.insert({scene_id, im_id, inst}).second) {
      Add(p, path, field, "expected one annotation per GT, found another");
    }
    const GtInfo& info = s.gt_info.at(im_id)[g];
    const std::string gt = "GT " + std::to_string(im_id) + "[" + std::to_string(g) + "] of scene " +
                           std::to_string(scene_id);
    if (a["category_id"].Int() != s.gt.at(im_id)[g].obj_id) {
      Add(p, path, field + ".category_id",
          "expected obj_id " + std::to_string(s.gt.at(im_id)[g].obj_id) + " (" + gt + "), found " +
              std::to_string(a["category_id"].Int()));
    }
    const int64_t area = a["area"].Integer(0);
    if (area != info.px_count_visib) {
      Add(p, path, field + ".area",
          "expected px_count_visib " + std::to_string(info.px_count_visib) + " (" + gt +
              "), found " + std::to_string(area));
    }
    const JsonField seg = a["segmentation"];
    Rle rle;
    const JsonField rle_size = seg["size"];
    if (rle_size.Size() != 2) rle_size.Fail("[height, width]");
    rle.height = rle_size.At(0).Int(0);
    rle.width = rle_size.At(1).Int(0);
    const JsonField counts = seg["counts"];
    rle.counts = RleCountsFromString(counts.String(), path.string(), counts.path());
    if (RleArea(rle) != info.px_count_visib) {
      Add(p, path, seg.path(),
          "expected " + std::to_string(info.px_count_visib) + " set pixels (px_count_visib of " +
              gt + "), found " + std::to_string(RleArea(rle)));
    }
    const Box& b = info.bbox_visib;
    const Box expected = {b[0], b[1], b[2] + 1, b[3] + 1};
    const JsonField bbox = a["bbox"];
    if (bbox.Size() != 4) bbox.Fail("[x, y, w, h]");
    const Box found = {bbox.At(0).Int(), bbox.At(1).Int(), bbox.At(2).Int(), bbox.At(3).Int()};
    if (found != expected) {
      Add(p, path, bbox.path(),
          "expected " + BoxText(expected) + " (bbox_visib of " + gt + " in whole pixels), found " +
              BoxText(found));
    }
    // bbox_obj: the in-image amodal mask's box (bop_toolkit's amodal COCO
    // box), so inside the image, around bbox and inside the whole
    // silhouette's box (scene_gt_info's bbox_obj in whole pixels). The masks
    // themselves are checked against scene_gt_info.json per image.
    const JsonField obj = a["bbox_obj"];
    if (obj.Size() != 4) obj.Fail("[x, y, w, h]");
    const Box o = {obj.At(0).Int(), obj.At(1).Int(), obj.At(2).Int(), obj.At(3).Int()};
    const Box& w = info.bbox_obj;
    auto inside = [](const Box& in, const Box& out) {  // [x, y, w, h] spans
      return in[0] >= out[0] && in[1] >= out[1] &&
             int64_t{in[0]} + in[2] <= int64_t{out[0]} + out[2] &&
             int64_t{in[1]} + in[3] <= int64_t{out[1]} + out[3];
    };
    const bool in_image = size.first <= 0 || inside(o, Box{0, 0, size.first, size.second});
    if (!in_image || !inside(found, o) || !inside(o, Box{w[0], w[1], w[2] + 1, w[3] + 1})) {
      Add(p, path, obj.path(),
          "expected the box of the in-image part of the amodal mask (inside "
          "the image, around bbox " +
              BoxText(found) + ", inside bbox_obj " + BoxText(w) + " of " + gt +
              " in whole pixels), found " + BoxText(o));
    }
    const bool ignore = info.visib_fract < kBop19VisibGtMin;
    if (a["ignore"].Int(0, 1) != (ignore ? 1 : 0)) {
      Add(p, path, field + ".ignore",
          std::string("expected ") + (ignore ? "1" : "0") + " (visib_fract " +
              std::to_string(info.visib_fract) + " of " + gt + (ignore ? " < 0.1" : " >= 0.1") +
              ", as bop_toolkit's calc_gt_coco.py)");
    }
    if (a["iscrowd"].Int(0, 1) != 0) {
      Add(p, path, field + ".iscrowd", "expected 0 (no crowd regions)");
    }
  }
  for (const auto& [scene_id, s] : scenes) {
    for (const auto& [im_id, infos] : s.gt_info) {
      for (size_t g = 0; g < infos.size(); ++g) {
        const int inst = s.gt_ellipse.at(im_id)[g].inst_id;
        if (infos[g].px_count_visib > 0 && !seen.count({scene_id, im_id, inst})) {
          Add(p, path, "annotations",
              "expected an annotation of GT " + std::to_string(im_id) + "[" + std::to_string(g) +
                  "] of scene " + std::to_string(scene_id) + " (visible), found none");
        }
      }
    }
  }
}

}  // namespace

void VerifyCocoExport(const fs::path& dir, const std::string& split,
                      const std::map<int, SceneAnnotations>& scenes, std::pair<int, int> size,
                      std::vector<VerifyProblem>& problems, const ModelsInfo* models) {
  const fs::path path = CocoInstancesPath(dir, split);
  std::error_code ec;
  if (!fs::exists(path, ec)) return;  // an occbench extension, optional
  try {
    CheckCocoFile(path, split, scenes, size, problems, models);
  } catch (const Error& e) {
    problems.push_back({e.file().empty() ? path.string() : e.file(), e.field(), e.message()});
  } catch (const std::exception& e) {
    problems.push_back({path.string(), "", e.what()});
  }
}

}  // namespace occ
