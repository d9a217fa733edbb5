#include "dataset/detections_file.h"

#include <cmath>
#include <set>

#include "dataset/atomic_io.h"
#include "dataset/method_file.h"
#include "dataset/strict_json.h"
#include "geometry/iou.h"
#include "util/error.h"

namespace occ {
namespace {

std::string EntryName(size_t i) { return "detections[" + std::to_string(i) + "]"; }

Json EntryJson(const Detection& d, const JsonOut& out, const std::string& name) {
  Json j;
  j["scene_id"] = d.scene_id;
  j["im_id"] = d.im_id;
  if (d.category.empty() == (d.obj_id == 0)) {
    out.Fail(name, "expected exactly one of obj_id and category");
  }
  if (d.category.empty()) {
    j["obj_id"] = d.obj_id;
  } else {
    j["category"] = d.category;
  }
  j["score"] = out.Number(d.score, name + ".score");
  j["bbox"] = out.Matrix(d.bbox.transpose(), name + ".bbox");
  if (d.ellipse) {
    const Ellipse& e = *d.ellipse;
    j["ellipse"] =
        out.Matrix(Eigen::Matrix<double, 1, 5>(e.cx, e.cy, e.a, e.b, e.theta), name + ".ellipse");
  }
  if (d.q) {
    j["Q"] = out.Matrix(Eigen::RowVector3d(d.q->x, d.q->y, d.q->l), name + ".Q");
  }
  auto six = [&](const std::array<double, 6>& v, const std::string& field) {
    return out.Matrix(Eigen::Map<const Eigen::Matrix<double, 1, 6>>(v.data()), name + "." + field);
  };
  if (d.offsets) j["offsets"] = six(*d.offsets, "offsets");
  if (d.sigma) j["sigma"] = six(*d.sigma, "sigma");
  if (d.sigma_obs) j["sigma_obs"] = out.Number(*d.sigma_obs, name + ".sigma_obs");
  if (d.inst_id) j["inst_id"] = *d.inst_id;
  return j;
}

int IntIn(JsonReader& r, const char* key, int64_t lo) {
  const int64_t v = r.Integer(key);
  if (v < lo || v > INT32_MAX) {
    throw r.Bad(
        key, "expected an integer in [" + std::to_string(lo) + ", 2^31), got " + std::to_string(v));
  }
  return static_cast<int>(v);
}

Detection EntryFromJson(JsonReader& e) {
  Detection d;
  d.scene_id = IntIn(e, "scene_id", 0);
  d.im_id = IntIn(e, "im_id", 0);
  const bool has_obj = e.Has("obj_id"), has_category = e.Has("category");
  if (has_obj && has_category) {
    throw e.Bad("category", "expected exactly one of obj_id and category, found both");
  }
  if (!has_obj && !has_category) {
    throw e.Bad("obj_id", "missing: expected obj_id or category");
  }
  if (has_obj) d.obj_id = IntIn(e, "obj_id", 1);
  if (has_category) {
    d.category = e.String("category");
    if (d.category.empty()) {
      throw e.Bad("category", "expected a non-empty category name");
    }
  }
  d.score = e.Number("score");
  const std::vector<double> b = e.Numbers("bbox", 4);
  if (!(b[2] >= 0 && b[3] >= 0)) {
    throw e.Bad("bbox", "expected [x, y, w, h] with w, h >= 0");
  }
  d.bbox = Eigen::Vector4d(b[0], b[1], b[2], b[3]);
  if (auto v = e.OptionalNumbers("ellipse", 5)) {
    const Ellipse el{(*v)[0], (*v)[1], (*v)[2], (*v)[3], (*v)[4]};
    if (!(el.a > 0 && el.b > 0)) {
      throw e.Bad("ellipse", "expected [cx, cy, a, b, theta] with a, b > 0");
    }
    d.ellipse = Canonical(el);
  }
  if (auto v = e.OptionalNumbers("Q", 3)) {
    if (!((*v)[2] > 0)) throw e.Bad("Q", "expected [Qx, Qy, Ql] with Ql > 0");
    d.q = Square{(*v)[0], (*v)[1], (*v)[2]};
  }
  if (auto v = e.OptionalNumbers("offsets", 6)) {
    if (!d.q) throw e.Bad("Q", "missing: offsets are relative to Q");
    Offsets o;
    std::copy(v->begin(), v->end(), o.begin());
    const std::optional<Ellipse> from = EllipseFromOffsets(o, *d.q);
    if (!from) {
      throw e.Bad("offsets", "do not describe an ellipse (ds <= log(1/2))");
    }
    if (d.ellipse && !(EllipseIoU(*from, *d.ellipse) >= 1 - 1e-6)) {
      throw e.Bad("offsets", "describe another ellipse than \"ellipse\" on Q");
    }
    d.offsets = o;
  }
  if (auto v = e.OptionalNumbers("sigma", 6)) {
    if (!d.offsets) throw e.Bad("offsets", "missing: sigma needs offsets");
    std::array<double, 6> s;
    for (int k = 0; k < 6; ++k) {
      if (!((*v)[k] >= 0)) throw e.Bad("sigma", "expected six sigmas >= 0");
      s[k] = (*v)[k];
    }
    d.sigma = s;
  }
  if (e.Has("sigma_obs")) {
    d.sigma_obs = e.Number("sigma_obs");
    if (!(*d.sigma_obs >= 0)) throw e.Bad("sigma_obs", "expected >= 0");
  }
  if (e.Has("inst_id")) d.inst_id = IntIn(e, "inst_id", 0);
  e.CheckNoUnknownKeys();
  return d;
}

}  // namespace

std::string EncodeDetections(const DetectionsFile& f) {
  const JsonOut out("detections file");
  std::string text = "{\n";
  text += "  \"format\": " + Json(kDetectionsFormat).dump() + ",\n";
  text += "  \"method\": " + Json(f.method).dump() + ",\n";
  text += "  \"dataset\": " + Json(f.dataset).dump() + ",\n";
  text += "  \"params\": " + f.params.dump() + ",\n";
  text += "  \"detections\": [";
  for (size_t i = 0; i < f.detections.size(); ++i) {
    text += i ? ",\n    " : "\n    ";
    text += EntryJson(f.detections[i], out, EntryName(i)).dump();
  }
  text += f.detections.empty() ? "]\n" : "\n  ]\n";
  return text + "}\n";
}

DetectionsFile DecodeDetections(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  JsonReader r(root, file);
  CheckFormatTag(r, kDetectionsFormat);
  DetectionsFile f;
  f.method = r.String("method");
  f.dataset = r.String("dataset");
  if (r.Has("params")) {
    f.params = r.json().at("params");
    if (!f.params.is_object()) throw r.Bad("params", "expected a JSON object");
  }
  for (JsonReader& e : r.Array("detections")) {
    f.detections.push_back(EntryFromJson(e));
  }
  for (size_t i = 1; i < f.detections.size(); ++i) {
    const bool first = f.detections[0].category.empty();
    if (f.detections[i].category.empty() == first) continue;
    throw BadInput(file, EntryName(i) + (first ? ".category" : ".obj_id"),
                   std::string("expected ") + (first ? "obj_id" : "category") +
                       " as detections[0]: a file's detections carry obj_id or "
                       "category, not a mix");
  }
  r.CheckNoUnknownKeys();
  return f;
}

void WriteDetections(const std::filesystem::path& path, const DetectionsFile& f) {
  WriteFileAtomic(path, EncodeDetections(f));
}

DetectionsFile ReadDetections(const std::filesystem::path& path) {
  return DecodeDetections(ReadFileBytes(path, kMethodFileLimit), path.string());
}

bool CarriesCategories(const DetectionsFile& f) {
  return !f.detections.empty() && !f.detections[0].category.empty();
}

void CheckDetectionsMatch(const DetectionsFile& f, const std::string& file,
                          const std::string& dataset_hash,
                          const std::map<int, SceneAnnotations>& scenes,
                          const std::map<int, std::string>* categories) {
  CheckSameDataset(f.dataset, file, dataset_hash);
  std::set<int> objects;
  for (const auto& [scene_id, s] : scenes) {
    for (const InstanceEllipsoid& e : s.ellipsoids) objects.insert(e.obj_id);
  }
  std::set<std::string> names;
  if (CarriesCategories(f)) {
    if (!categories) throw Failure("CheckDetectionsMatch: categories needed");
    for (const auto& [obj_id, c] : *categories) names.insert(c);
  }
  auto category_of = [&](int obj_id) -> std::string {
    auto it = categories->find(obj_id);
    return it == categories->end() ? "" : it->second;
  };
  for (size_t i = 0; i < f.detections.size(); ++i) {
    const Detection& d = f.detections[i];
    const std::string name = EntryName(i);
    auto scene = scenes.find(d.scene_id);
    if (scene == scenes.end()) {
      throw BadInput(file, name + ".scene_id",
                     "scene " + std::to_string(d.scene_id) + " is not in the dataset");
    }
    auto gts = scene->second.gt.find(d.im_id);
    if (gts == scene->second.gt.end()) {
      throw BadInput(
          file, name + ".im_id",
          "image " + std::to_string(d.im_id) + " is not in scene " + std::to_string(d.scene_id));
    }
    if (!d.category.empty()) {
      if (!names.count(d.category)) {
        std::string known;
        for (const std::string& c : names) known += (known.empty() ? "" : ", ") + c;
        throw BadInput(file, name + ".category",
                       "category '" + d.category +
                           "' is not in the dataset (its models' categories: " + known + ")");
      }
    } else if (!objects.count(d.obj_id)) {
      throw BadInput(file, name + ".obj_id",
                     "object " + std::to_string(d.obj_id) + " is not in the dataset");
    }
    if (!d.inst_id) continue;
    const auto& ell = scene->second.gt_ellipse.at(d.im_id);
    bool shown = false;
    for (size_t g = 0; g < ell.size(); ++g) {
      if (ell[g].inst_id != *d.inst_id) continue;
      shown = true;
      if (!d.category.empty()) {
        const std::string c = category_of(gts->second[g].obj_id);
        if (c != d.category) {
          throw BadInput(file, name + ".category",
                         "instance " + std::to_string(*d.inst_id) + " is of category '" + c +
                             "', not '" + d.category + "'");
        }
      } else if (gts->second[g].obj_id != d.obj_id) {
        throw BadInput(file, name + ".obj_id",
                       "instance " + std::to_string(*d.inst_id) + " is object " +
                           std::to_string(gts->second[g].obj_id) + ", not " +
                           std::to_string(d.obj_id));
      }
    }
    if (!shown) {
      throw BadInput(file, name + ".inst_id",
                     "instance " + std::to_string(*d.inst_id) + " is not in image " +
                         std::to_string(d.im_id) + " of scene " + std::to_string(d.scene_id));
    }
  }
}

Ellipse InscribedEllipse(const Eigen::Vector4d& b) {
  return Canonical({b[0] + b[2] / 2, b[1] + b[3] / 2, (b[2] + 1) / 2, (b[3] + 1) / 2, 0});
}

Ellipse DetectionEllipse(const Detection& d) {
  if (d.ellipse) return *d.ellipse;
  if (d.offsets && d.q) {
    if (auto e = EllipseFromOffsets(*d.offsets, *d.q)) return *e;
  }
  return InscribedEllipse(d.bbox);
}

}  // namespace occ
