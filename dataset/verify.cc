#include "dataset/verify.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <set>

#include "dataset/atomic_io.h"
#include "dataset/bop_scene.h"
#include "dataset/dataset_info.h"
#include "dataset/ellipse_gt.h"
#include "dataset/estimates_file.h"
#include "dataset/image_file.h"
#include "dataset/internal/verify_internal.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/models.h"
#include "dataset/png_io.h"
#include "dataset/scene_io.h"
#include "dataset/sha256.h"
#include "geometry/offsets.h"
#include "geometry/projection.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

namespace {

using verify_internal::Add;
using verify_internal::BoxText;
using verify_internal::CheckMembers;
using verify_internal::Num;
using verify_internal::Problems;
using verify_internal::Try;

// {"IM": {...}} (scene_camera, models_info) or {"IM": [{...}, ...]}.
void CheckIdMembers(const Json& root, bool lists, const std::set<std::string>& allowed,
                    const fs::path& file, Problems& p) {
  if (!root.is_object()) return;
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (!lists) {
      CheckMembers(*it, allowed, file, it.key(), p);
      continue;
    }
    if (!it->is_array()) continue;
    for (size_t i = 0; i < it->size(); ++i) {
      CheckMembers((*it)[i], allowed, file, it.key() + "[" + std::to_string(i) + "]", p);
    }
  }
}

std::optional<Json> ParseForMembers(const std::string& text) {
  try {
    return ParseJson(text, "");  // the nesting and duplicate-key limits too
  } catch (const std::exception&) {
    return std::nullopt;  // the reader reports the syntax error
  }
}

// Symbolic links anywhere in the dataset: occbench writes none (models_eval/
// holds hard links or copies), and one that loops (`up -> ..`, `a -> a`)
// sends a recursive reader round forever. Each is named, with its target.
void CheckNoSymlinks(const fs::path& dir, Problems& p) {
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    std::error_code lec;
    if (!it->is_symlink(lec)) continue;
    std::error_code tec, sec;
    const std::string target = fs::read_symlink(it->path(), tec).string();
    (void)fs::exists(it->path(), sec);  // sets sec for a link that loops
    std::string what = "a symbolic link (to \"" + ShortValue(target) + "\"";
    if (sec && sec != std::errc::no_such_file_or_directory) what += ", " + sec.message();
    Add(p, it->path(), "", what + "): a dataset holds files and folders only");
  }
  if (ec) Add(p, dir, "", "cannot list the dataset: " + ec.message());
}

void CheckManifestFile(const fs::path& dir, VerifyReport& r) {
  const fs::path path = dir / kManifestName;
  Problems& p = r.problems;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    Add(p, path, "", "expected the dataset's manifest, found no such file");
    return;
  }
  std::string text;
  std::vector<ManifestEntry> entries;
  if (!Try(p, path, [&] {
        text = ReadFileBytes(path);
        entries = ParseManifest(text, path.string());
      })) {
    return;
  }
  r.files = static_cast<int64_t>(entries.size());
  if (!text.empty() && text.back() != '\n') {
    Add(p, path, "line " + std::to_string(entries.size()),
        "expected a newline at the end of the last line");
  }
  // What ParseManifest accepts but SPEC section 3 does not write: binary-mode
  // markers, upper-case hex, unsorted lines.
  size_t pos = 0;
  for (size_t i = 0; i < entries.size(); ++i) {
    const std::string line = text.substr(pos, text.find('\n', pos) - pos);
    pos += line.size() + 1;
    const std::string field = "line " + std::to_string(i + 1);
    if (line[65] != ' ') {
      Add(p, path, field,
          "expected \"<sha256>  <path>\" (two spaces), found \"" + line.substr(64, 2) + "\"");
    }
    if (line.substr(0, 64) != entries[i].sha256) {
      Add(p, path, field, "expected a lower-case hex digest");
    }
    if (i > 0 && !(entries[i - 1].path < entries[i].path)) {
      Add(p, path, field,
          "expected paths sorted bytewise, without repeats; found \"" + entries[i].path +
              "\" after \"" + entries[i - 1].path + "\"");
    }
  }
  std::map<std::string, std::string> listed;
  for (const ManifestEntry& e : entries) listed.emplace(e.path, e.sha256);
  Try(p, path, [&] {
    const ManifestCheck c = VerifyManifest(dir);
    for (const std::string& f : c.missing) {
      Add(p, dir / f, "", "listed in MANIFEST.sha256, expected on disk, found no such file");
    }
    for (const std::string& f : c.mismatched) {
      std::string found = "?";
      Try(p, dir / f, [&] { found = Sha256FileHex(dir / f); });
      Add(p, dir / f, "", "sha256 expected " + listed[f] + " (MANIFEST.sha256), found " + found);
    }
    for (const std::string& f : c.extra) {
      Add(p, dir / f, "", "not listed in MANIFEST.sha256 (a stray file)");
    }
  });
}

// dataset.json; returns the image size its config gives ({0, 0} if none).
std::pair<int, int> CheckDatasetJson(const fs::path& dir, Problems& p, bool* from_bop) {
  const fs::path path = dir / kDatasetJsonName;
  std::pair<int, int> size{0, 0};
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    Add(p, path, "", "expected the dataset's description, found no such file");
    return size;
  }
  Try(p, path, [&] {
    const std::string text = ReadFileBytes(path);
    const DatasetInfo info = DecodeDatasetInfo(text, path.string());
    *from_bop = info.source.is_object() && info.source.value("kind", "") == "bop";
    if (auto j = ParseForMembers(text)) {
      CheckMembers(*j, {"config", "format", "occbench_version", "seed", "source"}, path, "", p);
    }
    const Json& c = info.config;
    const Json* img = &c;
    if (c.contains("image") && c["image"].is_object()) img = &c["image"];
    if (img->contains("width") && img->contains("height")) {
      const Json& w = (*img)["width"];
      const Json& h = (*img)["height"];
      if (w.is_number_integer() && h.is_number_integer() && w.get<int>() > 0 && h.get<int>() > 0) {
        size = {w.get<int>(), h.get<int>()};
      } else {
        Add(p, path, img == &c ? "config.width" : "config.image.width",
            "expected positive integer width and height");
      }
    }
  });
  return size;
}

std::optional<ModelsInfo> CheckModels(const fs::path& dir, Problems& p) {
  const fs::path path = ModelsInfoPath(dir);
  std::optional<ModelsInfo> models;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    Add(p, path, "", "expected the models' description, found no such file");
    return models;
  }
  Try(p, path, [&] {
    const std::string text = ReadFileBytes(path);
    models = DecodeModelsInfo(text, path.string());
    if (auto j = ParseForMembers(text)) {
      CheckIdMembers(
          *j, false,
          {"category", "diameter", "min_x", "min_y", "min_z", "size_x", "size_y", "size_z", "mvee"},
          path, p);
      for (auto it = j->begin(); it != j->end(); ++it) {
        if (it->is_object() && it->contains("mvee")) {
          CheckMembers((*it)["mvee"], {"R", "axes", "center"}, path, it.key() + ".mvee", p);
        }
      }
    }
  });
  if (!models) return models;
  for (const auto& [obj_id, m] : *models) {
    if (!fs::is_regular_file(ModelPlyPath(dir, obj_id), ec)) {
      Add(p, ModelPlyPath(dir, obj_id), "",
          "expected the model of obj_id " + std::to_string(obj_id) +
              " (models_info.json), found no such file");
    }
  }
  for (const auto& e : fs::directory_iterator(dir / kModelsDirName, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() == 14 && name.rfind("obj_", 0) == 0 && name.substr(10) == ".ply") {
      const int id = std::atoi(name.substr(4, 6).c_str());
      if (!models->count(id)) {
        Add(p, e.path(), "",
            "a model that models_info.json does not describe (obj_id " + std::to_string(id) + ")");
      }
    }
  }
  return models;
}

struct SceneRead {
  SceneAnnotations s;
  bool info_ok = false;  // scene_gt_info.json decoded: masks can be checked
  bool all_ok = false;   // all five decoded and agree with each other
};

// The five JSON files of a scene, each decoded on its own.
SceneRead ReadScene(const fs::path& scene_dir, Problems& p) {
  SceneRead out;
  SceneAnnotations& s = out.s;
  bool ok = true;
  auto read = [&](const char* name, bool lists, const std::set<std::string>& allowed, auto decode) {
    const fs::path path = scene_dir / name;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      Add(p, path, "", "expected a scene file, found no such file");
      ok = false;
      return;
    }
    ok &= Try(p, path, [&] {
      const std::string text = ReadFileBytes(path);
      decode(text, path.string());
      if (name == std::string(kSceneGtInfoName)) out.info_ok = true;
      if (auto j = ParseForMembers(text)) {
        if (j->is_array()) {
          for (size_t i = 0; i < j->size(); ++i)
            CheckMembers((*j)[i], allowed, path, "[" + std::to_string(i) + "]", p);
        } else {
          CheckIdMembers(*j, lists, allowed, path, p);
        }
      }
    });
  };
  read(kSceneCameraName, false, {"cam_K", "cam_R_w2c", "cam_t_w2c", "depth_scale"},
       [&](const std::string& t, const std::string& f) { s.camera = DecodeSceneCamera(t, f); });
  read(kSceneGtName, true, {"cam_R_m2c", "cam_t_m2c", "obj_id"},
       [&](const std::string& t, const std::string& f) { s.gt = DecodeSceneGt(t, f); });
  read(
      kSceneGtInfoName, true,
      {"bbox_obj", "bbox_visib", "px_count_all", "px_count_valid", "px_count_visib", "visib_fract"},
      [&](const std::string& t, const std::string& f) { s.gt_info = DecodeSceneGtInfo(t, f); });
  read(kSceneGtEllipseName, true, {"Q", "ellipse", "inst_id", "s", "visib_fract"},
       [&](const std::string& t, const std::string& f) {
         s.gt_ellipse = DecodeSceneGtEllipse(t, f);
       });
  read(kSceneGtEllipsoidName, false, {"R", "axes", "center", "inst_id", "obj_id"},
       [&](const std::string& t, const std::string& f) {
         s.ellipsoids = DecodeSceneGtEllipsoid(t, f);
       });
  out.all_ok = ok && Try(p, scene_dir, [&] { CheckSceneConsistency(s, scene_dir); });
  return out;
}

bool Close(double a, double b, double tol) {
  return std::abs(a - b) <= tol * (1 + std::max(std::abs(a), std::abs(b)));
}

// The JSON figures of one scene against each other and against the models.
void CheckSceneFigures(const SceneAnnotations& s, const fs::path& scene_dir,
                       const std::optional<ModelsInfo>& models, const fs::path& models_info,
                       Problems& p) {
  const fs::path gt_file = scene_dir / kSceneGtName;
  const fs::path ell_file = scene_dir / kSceneGtEllipseName;
  std::set<int> axes_checked;  // instances (reported once, not per image)
  for (const auto& [im, poses] : s.gt) {
    const Camera& cam = s.camera.at(im).camera;
    const auto& infos = s.gt_info.at(im);
    const auto& ells = s.gt_ellipse.at(im);
    std::set<int> seen;
    for (size_t g = 0; g < poses.size(); ++g) {
      const std::string key = std::to_string(im) + "[" + std::to_string(g) + "]";
      const GtEllipse& e = ells[g];
      const InstanceEllipsoid& inst = s.ellipsoids[e.inst_id];
      if (!seen.insert(e.inst_id).second) {
        Add(p, ell_file, key + ".inst_id",
            "expected each instance once per image, found inst_id " + std::to_string(e.inst_id) +
                " again");
      }
      if (models) {
        auto m = models->find(poses[g].obj_id);
        if (m == models->end()) {
          Add(p, gt_file, key + ".obj_id",
              "expected an obj_id of models_info.json, found " + std::to_string(poses[g].obj_id));
        } else {
          const Eigen::Vector3d from_pose = poses[g].R_m2c * m->second.mvee.center + poses[g].t_m2c;
          const Eigen::Vector3d from_world = cam.ToCamera(inst.ellipsoid.center);
          const double d = (from_pose - from_world).norm();
          if (d > 1e-3 + 1e-7 * from_world.norm()) {
            Add(p, gt_file, key + ".cam_t_m2c",
                "expected the pose to carry the model's MVEE centre onto "
                "instance " +
                    std::to_string(e.inst_id) +
                    "'s ellipsoid (scene_gt_ellipsoid.json), found it " + Num(d) + " mm away");
          }
          const bool first_time = axes_checked.insert(e.inst_id).second;
          for (int k = 0; k < 3 && first_time; ++k) {
            if (!Close(m->second.mvee.axes[k], inst.ellipsoid.axes[k], 1e-6)) {
              Add(p, scene_dir / kSceneGtEllipsoidName, "[" + std::to_string(e.inst_id) + "].axes",
                  "expected the axes of obj_id " + std::to_string(poses[g].obj_id) + "'s MVEE (" +
                      models_info.string() + "), found axis " + std::to_string(k) + " " +
                      Num(inst.ellipsoid.axes[k]) + " vs " + Num(m->second.mvee.axes[k]));
              break;
            }
          }
        }
      }
      // The GT ellipse: the projection of the instance's ellipsoid.
      const Projection proj = ProjectEllipsoid(inst.ellipsoid, cam);
      if (proj.status == ProjectionStatus::kEllipse && !e.ellipse) {
        Add(p, ell_file, key + ".ellipse",
            "expected the projected ellipsoid (wholly in front of the "
            "camera), found null");
      } else if (proj.status != ProjectionStatus::kEllipse && e.ellipse) {
        Add(p, ell_file, key + ".ellipse",
            std::string("expected null (the ellipsoid is ") + ToString(proj.status) +
                "), found an ellipse");
      } else if (e.ellipse) {
        const Ellipse& a = *e.ellipse;
        const Ellipse& b = *proj.ellipse;
        const double scale = 1e-6 * (1 + a.a);
        bool same = std::abs(a.cx - b.cx) <= scale && std::abs(a.cy - b.cy) <= scale &&
                    std::abs(a.a - b.a) <= scale && std::abs(a.b - b.b) <= scale;
        // The angle only matters when the ellipse is not nearly a circle.
        if (same && (a.a - a.b) > 1e-4 * a.a) {
          same = std::abs(RectifiedAngleDifference(a.theta, b.theta)) * (a.a - a.b) <= scale;
        }
        if (!same) {
          Add(p, ell_file, key + ".ellipse",
              "expected the projection of instance " + std::to_string(e.inst_id) +
                  "'s ellipsoid [" + Num(b.cx) + ", " + Num(b.cy) + ", " + Num(b.a) + ", " +
                  Num(b.b) + ", " + Num(b.theta) + "], found [" + Num(a.cx) + ", " + Num(a.cy) +
                  ", " + Num(a.a) + ", " + Num(a.b) + ", " + Num(a.theta) + "]");
        }
      }
      // Q and s from bbox_visib (SPEC section 2).
      const Box& bv = infos[g].bbox_visib;
      std::optional<Square> q;
      if (bv != kNoBox) {
        const Square sq = SquareFromBox(Eigen::Vector4d(bv[0], bv[1], bv[2], bv[3]));
        if (sq.l > 0) q = sq;
      }
      if (q.has_value() != e.q.has_value()) {
        Add(p, ell_file, key + ".Q",
            q ? "expected the square of bbox_visib " + BoxText(bv) + ", found null"
              : "expected null (bbox_visib " + BoxText(bv) + " has no extent), found a square");
      } else if (q && !(Close(q->x, e.q->x, 1e-9) && Close(q->y, e.q->y, 1e-9) &&
                        Close(q->l, e.q->l, 1e-9))) {
        Add(p, ell_file, key + ".Q",
            "expected [" + Num(q->x) + ", " + Num(q->y) + ", " + Num(q->l) + "] (from bbox_visib " +
                BoxText(bv) + "), found [" + Num(e.q->x) + ", " + Num(e.q->y) + ", " + Num(e.q->l) +
                "]");
      }
      if (e.q && e.ellipse) {
        const double s_exp = VisibilityScale(*e.ellipse, *e.q);
        if (!e.s || !Close(*e.s, s_exp, 1e-9)) {
          Add(p, ell_file, key + ".s",
              "expected Ql / El = " + Num(s_exp) + ", found " +
                  (e.s ? Num(*e.s) : std::string("null")));
        }
      } else if (e.s) {
        Add(p, ell_file, key + ".s", "expected null (no Q or no ellipse), found " + Num(*e.s));
      }
      if (!Close(e.visib_fract, infos[g].visib_fract, 1e-12)) {
        Add(p, ell_file, key + ".visib_fract",
            "expected " + Num(infos[g].visib_fract) + " (scene_gt_info.json), found " +
                Num(e.visib_fract));
      }
    }
  }
}

struct MaskStats {
  int64_t count = 0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  bool binary = true;
  void Add(int u, int v) {
    ++count;
    x0 = std::min(x0, u);
    y0 = std::min(y0, v);
    x1 = std::max(x1, u);
    y1 = std::max(y1, v);
  }
  Box box() const { return count == 0 ? kNoBox : Box{x0, y0, x1 - x0, y1 - y0}; }
};

bool SizeOk(int w, int h, std::pair<int, int> size, const fs::path& file, Problems& p) {
  if (w == size.first && h == size.second) return true;
  Add(p, file, "",
      "expected " + std::to_string(size.first) + "x" + std::to_string(size.second) +
          " pixels (dataset.json), found " + std::to_string(w) + "x" + std::to_string(h));
  return false;
}

// Which image files a scene has: a generated dataset rgb/IIIIII.png and
// depth/IIIIII.png for every image; an annotated one (from_bop) its
// source's image file and, when the scene has a depth/ folder, its depth.
struct ImageFiles {
  bool from_bop = false;
  bool depth = true;
};

// One image's files: rgb, depth and each GT's masks against
// scene_gt_info.json.
void CheckImage(const SceneAnnotations& s, const fs::path& scene_dir, int im,
                std::pair<int, int> size, const ImageFiles& files, PngScratch* png, Problems& p,
                int64_t& masks) {
  const fs::path info_file = scene_dir / kSceneGtInfoName;
  // A generated dataset's image is rgb/IIIIII.png, decoded whole; an
  // annotated one keeps its source's (JPEG, gray/), whose size is read from
  // the header.
  const std::string image = files.from_bop ? FindImageFile(scene_dir, im) : "";
  if (image.empty() || image == RgbPath("", im).generic_string()) {
    Try(p, RgbPath(scene_dir, im), [&] {
      const ImageRgb8 rgb = ReadPngRgb8(RgbPath(scene_dir, im), png);
      SizeOk(rgb.width, rgb.height, size, RgbPath(scene_dir, im), p);
    });
  } else {
    Try(p, scene_dir / image, [&] {
      const std::pair<int, int> wh = ImageFileSize(scene_dir / image);
      SizeOk(wh.first, wh.second, size, scene_dir / image, p);
    });
  }
  if (files.depth) {
    Try(p, DepthPath(scene_dir, im), [&] {
      const ImageGray16 d = ReadPngGray16(DepthPath(scene_dir, im), png);
      SizeOk(d.width, d.height, size, DepthPath(scene_dir, im), p);
    });
  }
  const auto& infos = s.gt_info.at(im);
  const int W = size.first, H = size.second;
  for (size_t g = 0; g < infos.size(); ++g) {
    const GtInfo& info = infos[g];
    const std::string key = std::to_string(im) + "[" + std::to_string(g) + "]";
    const fs::path mpath = MaskPath(scene_dir, im, g);
    const fs::path vpath = MaskVisibPath(scene_dir, im, g);
    ImageGray8 m, v;
    if (!Try(p, mpath, [&] { ReadPngGray8(mpath, &m, png); }) ||
        !SizeOk(m.width, m.height, size, mpath, p)) {
      continue;
    }
    if (!Try(p, vpath, [&] { ReadPngGray8(vpath, &v, png); }) ||
        !SizeOk(v.width, v.height, size, vpath, p)) {
      continue;
    }
    ++masks;
    MaskStats sm, sv;
    int64_t visible_outside = 0;
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        const size_t i = size_t(y) * W + x;
        const uint8_t a = m.data[i], b = v.data[i];
        if (a != 0 && a != 255) sm.binary = false;
        if (b != 0 && b != 255) sv.binary = false;
        if (a) sm.Add(x, y);
        if (b) sv.Add(x, y);
        if (b && !a) ++visible_outside;
      }
    }
    auto field = [&](const char* name) {
      return "scene_gt_info.json, field '" + key + "." + name + "'";
    };
    if (!sm.binary) Add(p, mpath, "", "expected pixel values 0 or 255 only");
    if (!sv.binary) Add(p, vpath, "", "expected pixel values 0 or 255 only");
    if (sv.count != info.px_count_visib) {
      Add(p, vpath, "",
          "set pixels: expected " + std::to_string(info.px_count_visib) + " (" +
              field("px_count_visib") + "), found " + std::to_string(sv.count));
    }
    if (sm.count != info.px_count_valid) {
      Add(p, mpath, "",
          "set pixels: expected " + std::to_string(info.px_count_valid) + " (" +
              field("px_count_valid") + "), found " + std::to_string(sm.count));
    }
    if (sv.box() != info.bbox_visib) {
      Add(p, vpath, "",
          "bounding box: expected " + BoxText(info.bbox_visib) + " (" + field("bbox_visib") +
              "), found " + BoxText(sv.box()));
    }
    const Box& bo = info.bbox_obj;
    const bool obj_inside =
        bo != kNoBox && bo[0] >= 0 && bo[1] >= 0 && bo[0] + bo[2] < W && bo[1] + bo[3] < H;
    if (obj_inside || bo == kNoBox) {
      if (sm.box() != bo) {
        Add(p, mpath, "",
            "bounding box: expected " + BoxText(bo) + " (" + field("bbox_obj") +
                ", inside the image), found " + BoxText(sm.box()));
      }
    } else if (sm.count > 0 &&
               (sm.x0 < bo[0] || sm.y0 < bo[1] || sm.x1 > bo[0] + bo[2] || sm.y1 > bo[1] + bo[3])) {
      Add(p, mpath, "",
          "bounding box: expected inside " + BoxText(bo) + " (" + field("bbox_obj") + "), found " +
              BoxText(sm.box()));
    }
    if (obj_inside && info.px_count_all != info.px_count_valid) {
      Add(p, info_file, key + ".px_count_all",
          "expected " + std::to_string(info.px_count_valid) + " (px_count_valid: bbox_obj " +
              BoxText(bo) + " lies inside the image), found " + std::to_string(info.px_count_all));
    }
    if (visible_outside > 0) {
      Add(p, vpath, "",
          "expected visible pixels inside the amodal mask " + mpath.filename().string() +
              ", found " + std::to_string(visible_outside) + " outside it");
    }
    const double fract =
        info.px_count_all > 0 ? double(info.px_count_visib) / info.px_count_all : 0.0;
    if (!Close(info.visib_fract, fract, 1e-12)) {
      Add(p, info_file, key + ".visib_fract",
          "expected px_count_visib / px_count_all = " + Num(fract) + ", found " +
              Num(info.visib_fract));
    }
  }
}

// Files in a scene folder that no annotation accounts for.
void CheckSceneFiles(const SceneAnnotations& s, const fs::path& scene_dir, const ImageFiles& files,
                     Problems& p) {
  std::set<std::string> expected = {kSceneCameraName, kSceneGtName, kSceneGtInfoName,
                                    kSceneGtEllipseName, kSceneGtEllipsoidName};
  auto rel = [&](const fs::path& f) { return f.lexically_relative(scene_dir).generic_string(); };
  for (const auto& [im, infos] : s.gt_info) {
    const std::string image = files.from_bop ? FindImageFile(scene_dir, im) : "";
    expected.insert(image.empty() ? rel(RgbPath(scene_dir, im)) : image);
    if (files.depth) expected.insert(rel(DepthPath(scene_dir, im)));
    for (size_t g = 0; g < infos.size(); ++g) {
      expected.insert(rel(MaskPath(scene_dir, im, g)));
      expected.insert(rel(MaskVisibPath(scene_dir, im, g)));
    }
  }
  std::error_code ec;
  std::vector<std::string> stray;
  for (auto it = fs::recursive_directory_iterator(scene_dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_directory(ec)) continue;
    const std::string r = rel(it->path());
    if (!expected.count(r)) stray.push_back(r);
  }
  std::sort(stray.begin(), stray.end());
  for (const std::string& r : stray) {
    Add(p, scene_dir / r, "",
        "unexpected file: no image or GT of the scene's annotation files "
        "names it");
  }
}

}  // namespace

std::string VerifyReport::Summary(size_t max_lines) const {
  if (ok()) {
    return "ok: " + std::to_string(images) + " images in " + std::to_string(scenes) + " scenes, " +
           std::to_string(masks) + " masks checked; " + std::to_string(files) +
           " files match the manifest\n";
  }
  std::string out;
  for (size_t i = 0; i < problems.size() && i < max_lines; ++i) {
    out += Error(Error::Kind::kBadInput, problems[i].file, problems[i].field, problems[i].message)
               .what();
    out += "\n";
  }
  if (problems.size() > max_lines) {
    out += "... and " + std::to_string(problems.size() - max_lines) + " more\n";
  }
  out +=
      std::to_string(problems.size()) + " problem" + (problems.size() == 1 ? "" : "s") + " found\n";
  return out;
}

VerifyReport VerifyDataset(const fs::path& dir, int threads) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw BadInput(dir.string(), "--data", "expected a dataset folder");
  }
  VerifyReport r;
  Problems& p = r.problems;
  CheckManifestFile(dir, r);
  CheckNoSymlinks(dir, p);
  bool from_bop = false;
  std::pair<int, int> size = CheckDatasetJson(dir, p, &from_bop);
  const std::optional<ModelsInfo> models = CheckModels(dir, p);
  std::map<int, fs::path> scenes;
  if (!Try(p, dir, [&] { scenes = ListScenes(dir); })) return r;

  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  std::map<int, SceneAnnotations> clean;  // scenes whose files all read
  bool all_clean = true;
  for (const auto& [scene_id, scene_dir] : scenes) {
    const SceneRead read = ReadScene(scene_dir, p);
    const SceneAnnotations* s = &read.s;
    ++r.scenes;
    all_clean &= read.all_ok;
    if (read.all_ok) {
      CheckSceneFigures(*s, scene_dir, models, ModelsInfoPath(dir), p);
      clean[scene_id] = read.s;
    }
    // The images as scene_gt_info.json lists them, even when other files of
    // the scene are broken.
    if (!read.info_ok) continue;
    // A scene annotated from a BOP dataset without depth/ (the source had
    // none) is checked without it; any other scene has a depth image each.
    ImageFiles files;
    files.from_bop = from_bop;
    std::error_code dec;
    files.depth = !from_bop || fs::is_directory(scene_dir / "depth", dec);
    CheckSceneFiles(*s, scene_dir, files, p);
    std::vector<int> ims;
    for (const auto& entry : s->gt_info) ims.push_back(entry.first);
    if (ims.empty()) continue;
    if (size.first <= 0) {  // no size in dataset.json: the first image's
      const std::string image = from_bop ? FindImageFile(scene_dir, ims[0]) : "";
      const fs::path first = image.empty() ? RgbPath(scene_dir, ims[0]) : scene_dir / image;
      Try(p, first, [&] { size = ImageFileSize(first); });
      if (size.first <= 0) continue;
    }
    std::vector<Problems> per_image(ims.size());
    std::vector<int64_t> masks(ims.size(), 0);
    tbb::enumerable_thread_specific<PngScratch> png;  // the PNG reader's, per thread
    arena.execute([&] {
      tbb::parallel_for(size_t{0}, ims.size(), [&](size_t i) {
        CheckImage(*s, scene_dir, ims[i], size, files, &png.local(), per_image[i], masks[i]);
      });
    });
    for (size_t i = 0; i < ims.size(); ++i) {
      p.insert(p.end(), per_image[i].begin(), per_image[i].end());
      r.masks += masks[i];
    }
    r.images += static_cast<int64_t>(ims.size());
  }
  const std::string split =
      scenes.empty() ? std::string() : scenes.begin()->second.parent_path().filename().string();
  // Against every scene only: a broken scene was reported already.
  if (all_clean && !scenes.empty())
    VerifyCocoExport(dir, split, clean, size, p, models ? &*models : nullptr);
  VerifyBopFiles(dir, split, clean, all_clean, size, p);
  return r;
}

}  // namespace occ
