#include "dataset/scene_io.h"

#include "dataset/atomic_io.h"
#include "dataset/layout.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

namespace {

template <typename Map>
void CheckSameImages(const SceneCamera& camera, const Map& other, const fs::path& scene_dir,
                     const char* other_name) {
  const std::string file = (scene_dir / other_name).string();
  for (const auto& entry : other) {
    if (!camera.count(entry.first)) {
      throw BadInput(file, std::to_string(entry.first),
                     std::string("image not listed in ") + kSceneCameraName);
    }
  }
  for (const auto& entry : camera) {
    if (!other.count(entry.first)) {
      throw BadInput(file, std::to_string(entry.first),
                     std::string("missing image (listed in ") + kSceneCameraName + ")");
    }
  }
}

}  // namespace

void CheckSceneConsistency(const SceneAnnotations& scene, const fs::path& scene_dir) {
  CheckSameImages(scene.camera, scene.gt, scene_dir, kSceneGtName);
  CheckSameImages(scene.camera, scene.gt_info, scene_dir, kSceneGtInfoName);
  CheckSameImages(scene.camera, scene.gt_ellipse, scene_dir, kSceneGtEllipseName);
  const std::string info_file = (scene_dir / kSceneGtInfoName).string();
  const std::string ellipse_file = (scene_dir / kSceneGtEllipseName).string();
  for (const auto& [im_id, poses] : scene.gt) {
    const std::string key = std::to_string(im_id);
    const size_t n = poses.size();
    const auto& infos = scene.gt_info.at(im_id);
    const auto& ellipses = scene.gt_ellipse.at(im_id);
    if (infos.size() != n) {
      throw BadInput(info_file, key,
                     "expected " + std::to_string(n) + " entries (as " + kSceneGtName +
                         "), found " + std::to_string(infos.size()));
    }
    if (ellipses.size() != n) {
      throw BadInput(ellipse_file, key,
                     "expected " + std::to_string(n) + " entries (as " + kSceneGtName +
                         "), found " + std::to_string(ellipses.size()));
    }
    for (size_t g = 0; g < n; ++g) {
      const std::string field = key + "[" + std::to_string(g) + "].inst_id";
      const int inst = ellipses[g].inst_id;
      if (inst < 0 || static_cast<size_t>(inst) >= scene.ellipsoids.size()) {
        throw BadInput(ellipse_file, field,
                       "expected an index into " + std::string(kSceneGtEllipsoidName) + " (0.." +
                           std::to_string(scene.ellipsoids.size()) + "), found " +
                           std::to_string(inst));
      }
      if (scene.ellipsoids[inst].obj_id != poses[g].obj_id) {
        throw BadInput(ellipse_file, field,
                       "instance " + std::to_string(inst) + " has obj_id " +
                           std::to_string(scene.ellipsoids[inst].obj_id) + " but " + kSceneGtName +
                           " says " + std::to_string(poses[g].obj_id));
      }
    }
  }
}

void WriteSceneAnnotations(const fs::path& scene_dir, const SceneAnnotations& scene) {
  try {
    CheckSceneConsistency(scene, scene_dir);
  } catch (const Error& e) {
    throw Error(Error::Kind::kFailure, e.file(), e.field(),
                "inconsistent scene annotations: " + e.message());
  }
  // Encode everything first: a failure leaves no file half-written.
  const std::string camera = EncodeSceneCamera(scene.camera);
  const std::string gt = EncodeSceneGt(scene.gt);
  const std::string info = EncodeSceneGtInfo(scene.gt_info);
  const std::string ellipse = EncodeSceneGtEllipse(scene.gt_ellipse);
  const std::string ellipsoid = EncodeSceneGtEllipsoid(scene.ellipsoids);
  WriteFile(scene_dir / kSceneCameraName, camera);
  WriteFile(scene_dir / kSceneGtName, gt);
  WriteFile(scene_dir / kSceneGtInfoName, info);
  WriteFile(scene_dir / kSceneGtEllipseName, ellipse);
  WriteFile(scene_dir / kSceneGtEllipsoidName, ellipsoid);
}

SceneAnnotations ReadSceneAnnotations(const fs::path& scene_dir) {
  SceneAnnotations s;
  s.camera = ReadSceneCamera(scene_dir / kSceneCameraName);
  s.gt = ReadSceneGt(scene_dir / kSceneGtName);
  s.gt_info = ReadSceneGtInfo(scene_dir / kSceneGtInfoName);
  s.gt_ellipse = ReadSceneGtEllipse(scene_dir / kSceneGtEllipseName);
  s.ellipsoids = ReadSceneGtEllipsoid(scene_dir / kSceneGtEllipsoidName);
  CheckSceneConsistency(s, scene_dir);
  return s;
}

}  // namespace occ
