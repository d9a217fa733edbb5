#include "dataset/bop_scene.h"

#include "dataset/atomic_io.h"
#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "util/error.h"

namespace occ {

namespace {

Json BoxJson(const Box& b) { return Json::array({b[0], b[1], b[2], b[3]}); }

Box ReadBox(const JsonField& f) {
  if (!f.json().is_array() || f.json().size() != 4) {
    f.Fail("a box [x, y, w, h] of 4 integers");
  }
  Box b;
  for (int i = 0; i < 4; ++i) b[i] = f.At(i).Int(-(1 << 30), 1 << 30);
  if ((b[2] < 0 || b[3] < 0) && b != kNoBox) {
    f.Fail("a box [x, y, w, h] with w, h >= 0, or [-1, -1, -1, -1]");
  }
  return b;
}

}  // namespace

std::string EncodeSceneCamera(const SceneCamera& cameras) {
  const JsonOut out(kSceneCameraName);
  std::vector<std::pair<std::string, Json>> members;
  for (const auto& [im_id, c] : cameras) {
    const std::string key = std::to_string(im_id);
    if (!(c.depth_scale > 0)) out.Fail(key + ".depth_scale", "not positive");
    Json j;
    j["cam_K"] = out.Matrix(c.camera.K, key + ".cam_K");
    j["cam_R_w2c"] = out.Matrix(c.camera.R_w2c, key + ".cam_R_w2c");
    j["cam_t_w2c"] = out.Matrix(c.camera.t_w2c, key + ".cam_t_w2c");
    j["depth_scale"] = out.Number(c.depth_scale, key + ".depth_scale");
    members.emplace_back(key, std::move(j));
  }
  return DumpMemberLines(members);
}

SceneCamera DecodeSceneCamera(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  SceneCamera out;
  for (const auto& [im_id, f] : JsonField(root, file).IdMembers()) {
    ImageCamera c;
    const JsonField K = f["cam_K"];
    c.camera.K = K.Matrix3();
    if (!(c.camera.K(0, 0) > 0 && c.camera.K(1, 1) > 0 && c.camera.K(1, 0) == 0 &&
          c.camera.K(2, 0) == 0 && c.camera.K(2, 1) == 0 && c.camera.K(2, 2) == 1)) {
      throw BadInput(file, K.path(),
                     "expected a pinhole K [fx, s, cx, 0, fy, cy, 0, 0, 1] "
                     "with fx, fy > 0");
    }
    c.camera.R_w2c = f["cam_R_w2c"].Rotation();
    c.camera.t_w2c = f["cam_t_w2c"].Vector<3>();
    const JsonField scale = f["depth_scale"];
    c.depth_scale = scale.Number();
    if (!(c.depth_scale > 0)) scale.Fail("a positive number");
    out.emplace(im_id, c);
  }
  return out;
}

std::string EncodeSceneGt(const SceneGt& gt) {
  const JsonOut out(kSceneGtName);
  std::vector<std::pair<std::string, Json>> members;
  for (const auto& [im_id, poses] : gt) {
    const std::string key = std::to_string(im_id);
    Json list = Json::array();
    for (size_t i = 0; i < poses.size(); ++i) {
      const std::string field = key + "[" + std::to_string(i) + "]";
      Json j;
      j["cam_R_m2c"] = out.Matrix(poses[i].R_m2c, field + ".cam_R_m2c");
      j["cam_t_m2c"] = out.Matrix(poses[i].t_m2c, field + ".cam_t_m2c");
      j["obj_id"] = poses[i].obj_id;
      list.push_back(std::move(j));
    }
    members.emplace_back(key, std::move(list));
  }
  return DumpMemberLines(members);
}

SceneGt DecodeSceneGt(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  SceneGt out;
  for (const auto& [im_id, f] : JsonField(root, file).IdMembers()) {
    std::vector<GtPose>& poses = out[im_id];
    for (size_t i = 0; i < f.Size(); ++i) {
      const JsonField g = f.At(i);
      GtPose p;
      p.obj_id = g["obj_id"].Int(1);
      p.R_m2c = g["cam_R_m2c"].Rotation();
      p.t_m2c = g["cam_t_m2c"].Vector<3>();
      poses.push_back(p);
    }
  }
  return out;
}

std::string EncodeSceneGtInfo(const SceneGtInfo& info) {
  const JsonOut out(kSceneGtInfoName);
  std::vector<std::pair<std::string, Json>> members;
  for (const auto& [im_id, infos] : info) {
    const std::string key = std::to_string(im_id);
    Json list = Json::array();
    for (size_t i = 0; i < infos.size(); ++i) {
      const GtInfo& g = infos[i];
      const std::string field = key + "[" + std::to_string(i) + "]";
      Json j;
      j["bbox_obj"] = BoxJson(g.bbox_obj);
      j["bbox_visib"] = BoxJson(g.bbox_visib);
      j["px_count_all"] = g.px_count_all;
      j["px_count_valid"] = g.px_count_valid;
      j["px_count_visib"] = g.px_count_visib;
      j["visib_fract"] = out.Number(g.visib_fract, field + ".visib_fract");
      list.push_back(std::move(j));
    }
    members.emplace_back(key, std::move(list));
  }
  return DumpMemberLines(members);
}

SceneGtInfo DecodeSceneGtInfo(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  SceneGtInfo out;
  for (const auto& [im_id, f] : JsonField(root, file).IdMembers()) {
    std::vector<GtInfo>& infos = out[im_id];
    for (size_t i = 0; i < f.Size(); ++i) {
      const JsonField g = f.At(i);
      GtInfo info;
      info.bbox_obj = ReadBox(g["bbox_obj"]);
      info.bbox_visib = ReadBox(g["bbox_visib"]);
      info.px_count_all = g["px_count_all"].Integer(0);
      info.px_count_valid = g["px_count_valid"].Integer(0);
      info.px_count_visib = g["px_count_visib"].Integer(0);
      info.visib_fract = g["visib_fract"].NumberIn(0, 1);
      if (info.px_count_visib > info.px_count_all || info.px_count_valid > info.px_count_all) {
        throw BadInput(file, g.path() + ".px_count_all",
                       "expected px_count_all >= px_count_visib and "
                       ">= px_count_valid");
      }
      infos.push_back(info);
    }
  }
  return out;
}

SceneCamera ReadSceneCamera(const std::filesystem::path& path) {
  return DecodeSceneCamera(ReadFileBytes(path), path.string());
}

SceneGt ReadSceneGt(const std::filesystem::path& path) {
  return DecodeSceneGt(ReadFileBytes(path), path.string());
}

SceneGtInfo ReadSceneGtInfo(const std::filesystem::path& path) {
  return DecodeSceneGtInfo(ReadFileBytes(path), path.string());
}

}  // namespace occ
