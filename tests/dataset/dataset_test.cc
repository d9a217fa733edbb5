// A whole (tiny) dataset written through the public API into a staged
// folder: layout, manifest, sha256sum, and Python's json module reading the
// files the way bop_toolkit's inout.load_json(keys_to_int=True) does.
#include <gtest/gtest.h>

#include <stdexcept>

#include "dataset/atomic_io.h"
#include "dataset/coco.h"
#include "dataset/dataset_info.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/models.h"
#include "dataset/png_io.h"
#include "dataset/scene_io.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 16, kH = 12;

// One scene, two images, one instance of obj 1.
void WriteTinyDataset(const fs::path& root) {
  DatasetInfo info;
  info.config = {{"preset", "unit"}};
  info.seed = 7;
  info.occbench_version = "test";
  WriteFile(root / kDatasetJsonName, EncodeDatasetInfo(info));
  fs::create_directories(root / kModelsDirName);
  ModelsInfo models;
  models[1].category = "unit";
  models[1].diameter = 50;
  models[1].size = {30, 20, 10};
  models[1].mvee.axes = {20, 15, 8};
  WriteFile(ModelsInfoPath(root), EncodeModelsInfo(models));
  PlyMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  WriteFile(ModelPlyPath(root, 1), EncodePly(mesh));

  const fs::path scene = SceneDir(root, "test", 0);
  CreateSceneFolders(scene);
  SceneAnnotations a;
  a.ellipsoids.push_back({0, 1, Ellipsoid{}});
  a.ellipsoids[0].ellipsoid.axes = {20, 15, 8};
  std::vector<CocoImage> images;
  std::vector<CocoAnnotation> annotations;
  for (int im = 0; im < 2; ++im) {
    a.camera[im].camera.K << 20, 0, 8, 0, 20, 6, 0, 0, 1;
    a.camera[im].camera.t_w2c = {0, 0, 500};
    a.gt[im] = {GtPose{1, Eigen::Matrix3d::Identity(), {0, 0, 500}}};
    std::vector<uint8_t> bits(kW * kH, 0);
    for (int y = 3; y < 8; ++y) {
      for (int x = 4 + im; x < 10; ++x) bits[y * kW + x] = 1;
    }
    const ImageGray8 mask = MaskImage(kW, kH, bits.data());
    WritePng(MaskPath(scene, im, 0), mask);
    WritePng(MaskVisibPath(scene, im, 0), mask);
    WritePng(RgbPath(scene, im), ImageRgb8{kW, kH, std::vector<uint8_t>(3 * kW * kH, 90)});
    std::vector<float> depth(kW * kH, 480.f);
    WritePng(DepthPath(scene, im), QuantiseDepth(kW, kH, depth.data()));
    GtInfo gi;
    gi.bbox_obj = gi.bbox_visib = {4 + im, 3, 6 - im, 5};
    gi.px_count_all = gi.px_count_valid = gi.px_count_visib = (6 - im) * 5;
    gi.visib_fract = 1;
    a.gt_info[im] = {gi};
    GtEllipse ge;
    ge.ellipse = Ellipse{7, 5, 4, 3, 0};
    ge.q = Square{7, 5.5, std::hypot(6.0 - im, 5.0)};
    ge.s = ge.q->l / 10;
    ge.visib_fract = 1;
    a.gt_ellipse[im] = {ge};
    CocoImage ci{
        CocoImageId(0, im), RgbPath(SceneDir("", "test", 0), im).generic_string(), kW, kH, 0, im};
    images.push_back(ci);
    CocoAnnotation ca;
    ca.id = im + 1;
    ca.image_id = ci.id;
    ca.segmentation = EncodeRle(bits.data(), kH, kW);
    ca.bbox = ca.bbox_obj = gi.bbox_visib;
    ca.ellipse = ge.ellipse;
    ca.visib_fract = 1;
    annotations.push_back(ca);
  }
  WriteSceneAnnotations(scene, a);
  fs::create_directories(root / kCocoDirName);
  WriteFile(CocoInstancesPath(root, "test"),
            BuildCocoInstances(images, annotations, {{1, "duck", "object"}}).dump());
  WriteManifest(root);
}

TEST(Dataset, StagedWriteCommitVerifyAndReadBack) {
  test::TempFolder dir;
  const fs::path out = dir.path() / "ds";
  {
    StagedDirectory staged(out, false, kDatasetJsonName);
    WriteTinyDataset(staged.path());
    staged.Commit();
  }
  EXPECT_EQ(test::Entries(dir.path()), std::vector<std::string>{"ds"});
  EXPECT_TRUE(VerifyManifest(out).ok());
  const std::string cd = "cd '" + out.string() + "' && ";
  const test::RunResult sum = test::Shell(cd + "sha256sum -c --quiet --strict " + kManifestName);
  EXPECT_EQ(sum.status, 0) << sum.out;
  const SceneAnnotations a = ReadSceneAnnotations(SceneDir(out, "test", 0));
  EXPECT_EQ(a.gt_info.at(1)[0].px_count_visib, 25);
  const ImageGray8 m = ReadPngGray8(MaskVisibPath(SceneDir(out, "test", 0), 1, 0));
  int64_t count = 0;
  for (uint8_t v : m.data) count += v == 255;
  EXPECT_EQ(count, 25);
  EXPECT_EQ(ReadPngGray16(DepthPath(SceneDir(out, "test", 0), 0)).data[0],
            4800);  // 480 mm at depth_scale 0.1
  EXPECT_EQ(ReadDatasetInfo(out / kDatasetJsonName).seed, 7u);
  EXPECT_EQ(ReadModelsInfo(ModelsInfoPath(out)).at(1).diameter, 50);

  // Same inputs, same bytes: the dataset hash is reproducible.
  test::TempFolder again;
  WriteTinyDataset(again.path());
  EXPECT_EQ(DatasetHash(again.path()), DatasetHash(out));
}

TEST(Dataset, FailureMidwayLeavesNoOutputFolder) {
  test::TempFolder dir;
  try {
    StagedDirectory staged(dir.path() / "ds", false);
    WriteTinyDataset(staged.path());
    throw BadInput("config.json", "visibility", "cannot be met");
  } catch (const Error&) {
  }
  EXPECT_TRUE(test::Entries(dir.path()).empty());
}

TEST(Dataset, PythonJsonReadsEveryFileAsBopToolkitDoes) {
  if (test::Shell("python3 -c 'import json'").status != 0) {
    GTEST_SKIP() << "python3 not available";
  }
  test::TempFolder dir;
  WriteTinyDataset(dir.path());
  // bop_toolkit's load_json(keys_to_int=True), then the reshapes of
  // load_scene_camera / load_scene_gt, with plain lists.
  const std::string script = R"PY(
import json, sys, os
root = sys.argv[1]
def load(p):
    conv = lambda x: {int(k) if k.lstrip('-').isdigit() else k: v for k, v in x.items()}
    with open(os.path.join(root, p)) as f:
        return json.load(f, object_hook=conv)
sc = 'test/000000/'
cam = load(sc + 'scene_camera.json')
assert sorted(cam) == [0, 1], cam.keys()
assert len(cam[0]['cam_K']) == 9 and len(cam[0]['cam_R_w2c']) == 9
assert len(cam[0]['cam_t_w2c']) == 3 and cam[0]['depth_scale'] == 0.1
gt = load(sc + 'scene_gt.json')
assert gt[1][0]['obj_id'] == 1 and len(gt[1][0]['cam_R_m2c']) == 9
info = load(sc + 'scene_gt_info.json')
assert info[1][0]['bbox_visib'] == [5, 3, 5, 5] and info[1][0]['px_count_visib'] == 25
ell = load(sc + 'scene_gt_ellipse.json')
assert ell[0][0]['ellipse'] == [7.0, 5.0, 4.0, 3.0, 0.0] and ell[0][0]['inst_id'] == 0
ellipsoids = load(sc + 'scene_gt_ellipsoid.json')
assert ellipsoids[0]['axes'] == [20.0, 15.0, 8.0]
models = load('models/models_info.json')
assert models[1]['diameter'] == 50 and 'mvee' in models[1]
ds = load('dataset.json')
assert ds['seed'] == 7 and ds['format'] == 'occbench-dataset/1'
coco = load('coco/instances_test.json')
assert coco['annotations'][1]['area'] == 25 and coco['annotations'][1]['iscrowd'] == 0
assert coco['images'][1]['file_name'] == 'test/000000/rgb/000001.png'
with open(os.path.join(root, 'models/obj_000001.ply'), 'rb') as f:
    assert f.readline() == b'ply\n'
    assert f.readline() == b'format binary_little_endian 1.0\n'
print('ok')
)PY";
  WriteFile(dir.path() / "check.py", script);
  const std::string cmd =
      "python3 '" + (dir.path() / "check.py").string() + "' '" + dir.path().string() + "'";
  const test::RunResult r = test::Shell(cmd);
  EXPECT_EQ(r.status, 0) << r.out;
}

}  // namespace
}  // namespace occ
