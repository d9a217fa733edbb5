#include "dataset/bop_dataset.h"

#include <algorithm>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include "dataset/atomic_io.h"
#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

CameraInfo CameraInfoFromK(const Eigen::Matrix3d& K, int width, int height, double depth_scale) {
  CameraInfo c;
  c.fx = K(0, 0);
  c.fy = K(1, 1);
  c.cx = K(0, 2);
  c.cy = K(1, 2);
  c.width = width;
  c.height = height;
  c.depth_scale = depth_scale;
  return c;
}

Eigen::Matrix3d CameraInfoK(const CameraInfo& c) {
  Eigen::Matrix3d K;
  K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return K;
}

std::string EncodeCameraInfo(const CameraInfo& c) {
  const JsonOut out(kCameraJsonName);
  if (!(c.fx > 0 && c.fy > 0)) out.Fail("fx", "focal lengths must be > 0");
  if (!(c.depth_scale > 0)) out.Fail("depth_scale", "not positive");
  if (c.width < 1 || c.height < 1) out.Fail("width", "image size must be >= 1");
  // Keys sorted, as save_json writes them.
  return DumpMemberLines({{"cx", out.Number(c.cx, "cx")},
                          {"cy", out.Number(c.cy, "cy")},
                          {"depth_scale", out.Number(c.depth_scale, "depth_scale")},
                          {"fx", out.Number(c.fx, "fx")},
                          {"fy", out.Number(c.fy, "fy")},
                          {"height", c.height},
                          {"width", c.width}});
}

CameraInfo DecodeCameraInfo(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  const JsonField f(root, file);
  CameraInfo c;
  auto positive = [&](const char* name) {
    const JsonField v = f[name];
    const double x = v.Number();
    if (!(x > 0)) v.Fail("a positive number");
    return x;
  };
  c.cx = f["cx"].Number();
  c.cy = f["cy"].Number();
  c.depth_scale = positive("depth_scale");
  c.fx = positive("fx");
  c.fy = positive("fy");
  c.height = f["height"].Int(1);
  c.width = f["width"].Int(1);
  return c;
}

std::vector<TestTarget> SceneTestTargets(int scene_id, const SceneGt& gt, const SceneGtInfo& info) {
  std::vector<TestTarget> out;
  for (const auto& [im_id, poses] : gt) {
    const auto it = info.find(im_id);
    if (it == info.end() || it->second.size() != poses.size()) {
      throw Failure("test targets: scene " + std::to_string(scene_id) + " image " +
                    std::to_string(im_id) +
                    ": scene_gt.json and scene_gt_info.json disagree on its GTs");
    }
    // obj_ids in the order their first GT visible enough comes in
    // scene_gt.json, as bop_toolkit's enumerate_test_targets.py (a dict in
    // insertion order) lists them.
    const size_t first = out.size();
    for (size_t g = 0; g < poses.size(); ++g) {
      if (!(it->second[g].visib_fract >= kBop19VisibGtMin)) continue;
      size_t k = first;
      while (k < out.size() && out[k].obj_id != poses[g].obj_id) ++k;
      if (k == out.size()) {
        out.push_back({scene_id, im_id, poses[g].obj_id, 1});
      } else {
        ++out[k].inst_count;
      }
    }
  }
  return out;
}

std::string EncodeTestTargets(std::vector<TestTarget> targets) {
  const JsonOut out(kTestTargetsName);
  // bop_toolkit's order: scenes and images ascending, an image's objects as
  // given (SceneTestTargets: first appearance in scene_gt.json).
  std::stable_sort(targets.begin(), targets.end(), [](const TestTarget& a, const TestTarget& b) {
    return std::make_pair(a.scene_id, a.im_id) < std::make_pair(b.scene_id, b.im_id);
  });
  std::set<std::tuple<int, int, int>> seen;
  std::vector<Json> elements;
  for (size_t i = 0; i < targets.size(); ++i) {
    const TestTarget& t = targets[i];
    const std::string field = "[" + std::to_string(i) + "]";
    if (!seen.insert(t.Key()).second) out.Fail(field, "(scene_id, im_id, obj_id) twice");
    if (t.inst_count < 1) out.Fail(field + ".inst_count", "must be >= 1");
    Json j;  // std::map order: im_id, inst_count, obj_id, scene_id
    j["im_id"] = t.im_id;
    j["inst_count"] = t.inst_count;
    j["obj_id"] = t.obj_id;
    j["scene_id"] = t.scene_id;
    elements.push_back(std::move(j));
  }
  return DumpElementLines(elements);
}

std::vector<TestTarget> DecodeTestTargets(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  const JsonField list(root, file);
  std::vector<TestTarget> out;
  for (size_t i = 0; i < list.Size(); ++i) {
    const JsonField e = list.At(i);
    TestTarget t;
    t.im_id = e["im_id"].Int(0);
    t.inst_count = e["inst_count"].Int(1);
    t.obj_id = e["obj_id"].Int(1);
    t.scene_id = e["scene_id"].Int(0);
    out.push_back(t);
  }
  return out;
}

void WriteModelsEval(const fs::path& root) {
  const fs::path from = root / kModelsDirName, to = root / kModelsEvalDirName;
  std::error_code ec;
  fs::create_directories(to, ec);
  if (ec) {
    throw Error(Error::Kind::kFailure, to.string(), "", "cannot create folder: " + ec.message());
  }
  std::vector<fs::path> files;
  for (fs::directory_iterator it(from, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file()) files.push_back(it->path().filename());
  if (ec) {
    throw Error(Error::Kind::kFailure, from.string(), "", "cannot list folder: " + ec.message());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& name : files) LinkOrCopyFile(from / name, to / name);
}

}  // namespace occ
