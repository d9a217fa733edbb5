// The dataset-level BOP files' part of VerifyDataset (dataset/verify.h):
// camera.json, models_eval/ and test_targets_bop19.json
// (dataset/bop_dataset.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "dataset/atomic_io.h"
#include "dataset/bop_dataset.h"
#include "dataset/internal/verify_internal.h"
#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "dataset/verify.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

namespace {

using verify_internal::Add;
using verify_internal::CheckMembers;
using verify_internal::Num;
using verify_internal::Problems;
using verify_internal::Try;

bool Same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); }

std::string Rel(const fs::path& dir, const fs::path& file) {
  return file.lexically_relative(dir).generic_string();
}

void CheckCameraJson(const fs::path& dir, const std::map<int, SceneAnnotations>& scenes,
                     const std::string& split, std::pair<int, int> size, Problems& p) {
  const fs::path path = dir / kCameraJsonName;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    Add(p, path, "",
        "expected the dataset's camera (bop_toolkit's camera.json), found no "
        "such file (datasets from before 2026-12-16 lack it: regenerate)");
    return;
  }
  CameraInfo c;
  if (!Try(p, path, [&] {
        const std::string text = ReadFileBytes(path);
        c = DecodeCameraInfo(text, path.string());
        CheckMembers(ParseJson(text, path.string()),
                     {"cx", "cy", "depth_scale", "fx", "fy", "height", "width"}, path, "", p);
      })) {
    return;
  }
  if (size.first > 0 && c.width != size.first) {
    Add(p, path, "width",
        "expected " + std::to_string(size.first) + " (dataset.json), found " +
            std::to_string(c.width));
  }
  if (size.second > 0 && c.height != size.second) {
    Add(p, path, "height",
        "expected " + std::to_string(size.second) + " (dataset.json), found " +
            std::to_string(c.height));
  }
  // Every image has this camera's K and depth scale; each field is reported
  // once, at the first image that differs.
  struct Entry {
    const char* name;
    double value;
    double (*of)(const ImageCamera&);
  };
  const Entry entries[] = {
      {"fx", c.fx, [](const ImageCamera& i) { return i.camera.K(0, 0); }},
      {"fy", c.fy, [](const ImageCamera& i) { return i.camera.K(1, 1); }},
      {"cx", c.cx, [](const ImageCamera& i) { return i.camera.K(0, 2); }},
      {"cy", c.cy, [](const ImageCamera& i) { return i.camera.K(1, 2); }},
      {"depth_scale", c.depth_scale, [](const ImageCamera& i) { return i.depth_scale; }},
  };
  for (const Entry& e : entries) {
    bool reported = false;
    for (const auto& [scene_id, s] : scenes) {
      for (const auto& [im, cam] : s.camera) {
        if (Same(e.value, e.of(cam))) continue;
        const fs::path sc = SceneDir(dir, split, scene_id) / kSceneCameraName;
        Add(p, path, e.name,
            "expected every image's value, found " + Num(e.value) + " where " + Rel(dir, sc) +
                " image " + std::to_string(im) + " has " + Num(e.of(cam)));
        reported = true;
        break;
      }
      if (reported) break;
    }
  }
  for (const auto& [scene_id, s] : scenes) {
    for (const auto& [im, cam] : s.camera) {
      if (cam.camera.K(0, 1) != 0) {
        Add(p, SceneDir(dir, split, scene_id) / kSceneCameraName, std::to_string(im) + ".cam_K",
            "expected zero skew (camera.json has none), found " + Num(cam.camera.K(0, 1)));
      }
    }
  }
}

// Regular files and other entries of a folder, by name.
std::map<std::string, fs::path> Entries(const fs::path& folder) {
  std::map<std::string, fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    out[it->path().filename().string()] = it->path();
  return out;
}

void CheckModelsEval(const fs::path& dir, Problems& p) {
  const fs::path models = dir / kModelsDirName, eval = dir / kModelsEvalDirName;
  std::error_code ec;
  if (!fs::is_directory(models, ec)) return;  // reported with models_info.json
  if (fs::is_symlink(eval, ec) || !fs::is_directory(eval, ec)) {
    Add(p, eval, "",
        fs::is_symlink(eval, ec)
            ? "expected a folder holding the files of models/, found a "
              "symbolic link"
            : "expected a folder holding the files of models/ (bop_toolkit's "
              "scripts read models_eval/), found no such folder (datasets from before "
              "2026-12-16 lack it: regenerate)");
    return;
  }
  const auto want = Entries(models), have = Entries(eval);
  for (const auto& [name, from] : want) {
    if (!fs::is_regular_file(from, ec)) continue;
    const fs::path to = eval / name;
    const auto it = have.find(name);
    if (it == have.end()) {
      Add(p, to, "", "expected the same bytes as " + Rel(dir, from) + ", found no such file");
      continue;
    }
    if (fs::is_symlink(to, ec)) {
      Add(p, to, "",
          "expected a regular file with the bytes of " + Rel(dir, from) +
              ", found a symbolic link");
      continue;
    }
    std::string a, b;
    if (!Try(p, to, [&] {
          a = ReadFileBytes(from);
          b = ReadFileBytes(to);
        })) {
      continue;
    }
    if (a != b) {
      size_t at = 0;
      while (at < a.size() && at < b.size() && a[at] == b[at]) ++at;
      Add(p, to, "",
          "expected the same bytes as " + Rel(dir, from) +
              ", found different bytes (the first at offset " + std::to_string(at) + "; " +
              std::to_string(b.size()) + " bytes, " + std::to_string(a.size()) + " expected)");
    }
  }
  for (const auto& [name, path] : have) {
    if (!want.count(name)) {
      Add(p, path, "",
          "expected only the files of models/, found one that models/ does "
          "not hold");
    }
  }
}

void CheckTestTargets(const fs::path& dir, const std::string& split,
                      const std::map<int, SceneAnnotations>& scenes, bool all_scenes, Problems& p) {
  const fs::path path = dir / kTestTargetsName;
  std::error_code ec;
  const bool present = fs::exists(fs::symlink_status(path, ec));
  if (split != kTestSplitName) {
    if (present) {
      Add(p, path, "",
          "expected no such file: BOP19's test targets are written for split "
          "\"test\" only, this dataset's split is \"" +
              split + "\"");
    }
    return;
  }
  if (!present) {
    Add(p, path, "",
        "expected BOP19's test targets (split \"test\"), found no such file "
        "(datasets from before 2026-12-16 lack it: regenerate)");
    return;
  }
  std::vector<TestTarget> found;
  if (!Try(p, path, [&] {
        const std::string text = ReadFileBytes(path);
        found = DecodeTestTargets(text, path.string());
        const Json j = ParseJson(text, path.string());
        for (size_t i = 0; i < j.size(); ++i)
          CheckMembers(j[i], {"im_id", "inst_count", "obj_id", "scene_id"}, path,
                       "[" + std::to_string(i) + "]", p);
      })) {
    return;
  }
  std::set<std::tuple<int, int, int>> once;
  for (size_t i = 0; i < found.size(); ++i) {
    const auto image = [&](size_t k) { return std::make_pair(found[k].scene_id, found[k].im_id); };
    if ((i > 0 && image(i) < image(i - 1)) || !once.insert(found[i].Key()).second) {
      Add(p, path, "[" + std::to_string(i) + "]",
          "expected entries sorted by scene_id, im_id, each (scene_id, "
          "im_id, obj_id) once");
    }
  }
  if (!all_scenes) return;                            // a broken scene was reported already
  std::map<std::tuple<int, int, int>, int> expected;  // -> inst_count
  std::vector<std::tuple<int, int, int>> order;       // bop_toolkit's
  for (const auto& [scene_id, s] : scenes) {
    if (!Try(p, SceneDir(dir, split, scene_id), [&] {
          for (const TestTarget& t : SceneTestTargets(scene_id, s.gt, s.gt_info)) {
            expected[t.Key()] = t.inst_count;
            order.push_back(t.Key());
          }
        })) {
      return;
    }
  }
  // Within an image, the objects in the order of their first GT visible
  // enough in scene_gt.json (bop_toolkit's enumerate_test_targets.py).
  std::vector<std::tuple<int, int, int>> listed_order;
  for (const TestTarget& t : found)
    if (expected.count(t.Key())) listed_order.push_back(t.Key());
  std::vector<std::tuple<int, int, int>> expected_order;
  for (const auto& key : order)
    if (once.count(key)) expected_order.push_back(key);
  for (size_t i = 0; i < listed_order.size() && i < expected_order.size(); ++i) {
    if (listed_order[i] == expected_order[i]) continue;
    const auto& [s, im, obj] = expected_order[i];
    Add(p, path, "",
        "expected the objects of scene_id " + std::to_string(s) + ", im_id " + std::to_string(im) +
            " in the order of their first GT with visib_fract >= 0.1 in "
            "scene_gt.json (bop_toolkit's), obj_id " +
            std::to_string(obj) + " at this place, found obj_id " +
            std::to_string(std::get<2>(listed_order[i])));
    break;
  }
  auto where = [&](const TestTarget& t) {
    return "scene_id " + std::to_string(t.scene_id) + ", im_id " + std::to_string(t.im_id) +
           ", obj_id " + std::to_string(t.obj_id);
  };
  auto info_file = [&](int scene_id) {
    return Rel(dir, SceneDir(dir, split, scene_id) / kSceneGtInfoName);
  };
  std::set<std::tuple<int, int, int>> listed;
  for (size_t i = 0; i < found.size(); ++i) {
    const TestTarget& t = found[i];
    listed.insert(t.Key());
    const std::string field = "[" + std::to_string(i) + "]";
    const auto it = expected.find(t.Key());
    if (it == expected.end()) {
      Add(p, path, field,
          "expected no entry for " + where(t) +
              ": no GT of that object with "
              "visib_fract >= 0.1 in that image (" +
              info_file(t.scene_id) + ")");
    } else if (it->second != t.inst_count) {
      Add(p, path, field + ".inst_count",
          "expected " + std::to_string(it->second) + " (the GTs of " + where(t) +
              " with visib_fract >= 0.1 in " + info_file(t.scene_id) + "), found " +
              std::to_string(t.inst_count));
    }
  }
  for (const auto& [key, n] : expected) {
    if (listed.count(key)) continue;
    const TestTarget t{std::get<0>(key), std::get<1>(key), std::get<2>(key), n};
    Add(p, path, "",
        "expected an entry for " + where(t) + " (inst_count " + std::to_string(n) +
            ": GTs with visib_fract >= 0.1 in " + info_file(t.scene_id) + "), found none");
  }
}

}  // namespace

void VerifyBopFiles(const fs::path& dir, const std::string& split,
                    const std::map<int, SceneAnnotations>& scenes, bool all_scenes,
                    std::pair<int, int> size, std::vector<VerifyProblem>& problems) {
  CheckCameraJson(dir, scenes, split, size, problems);
  CheckModelsEval(dir, problems);
  CheckTestTargets(dir, split, scenes, all_scenes, problems);
}

}  // namespace occ
