#include "dataset/layout.h"

#include <cstdio>

#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

std::string Pad6(int64_t id) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06lld", static_cast<long long>(id));
  return buf;
}

fs::path SceneDir(const fs::path& root, const std::string& split, int scene_id) {
  return root / split / Pad6(scene_id);
}

fs::path RgbPath(const fs::path& scene_dir, int im_id) {
  return scene_dir / "rgb" / (Pad6(im_id) + ".png");
}

fs::path DepthPath(const fs::path& scene_dir, int im_id) {
  return scene_dir / "depth" / (Pad6(im_id) + ".png");
}

fs::path MaskPath(const fs::path& scene_dir, int im_id, int gt_index) {
  return scene_dir / "mask" / (Pad6(im_id) + "_" + Pad6(gt_index) + ".png");
}

fs::path MaskVisibPath(const fs::path& scene_dir, int im_id, int gt_index) {
  return scene_dir / "mask_visib" / (Pad6(im_id) + "_" + Pad6(gt_index) + ".png");
}

void CreateSceneFolders(const fs::path& scene_dir) {
  for (const char* sub : {"rgb", "depth", "mask", "mask_visib"}) {
    std::error_code ec;
    fs::create_directories(scene_dir / sub, ec);
    if (ec) {
      throw Error(Error::Kind::kFailure, (scene_dir / sub).string(), "",
                  "cannot create folder: " + ec.message());
    }
  }
}

fs::path ModelsInfoPath(const fs::path& root) { return root / kModelsDirName / kModelsInfoName; }

fs::path ModelPlyPath(const fs::path& root, int obj_id) {
  return root / kModelsDirName / ("obj_" + Pad6(obj_id) + ".ply");
}

fs::path CocoInstancesPath(const fs::path& root, const std::string& split) {
  return root / kCocoDirName / ("instances_" + split + ".json");
}

}  // namespace occ
