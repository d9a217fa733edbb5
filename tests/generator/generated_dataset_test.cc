// A generated dataset checked against independent truth: masks against the
// GT ellipses, the counts and boxes against the written masks, depth against
// rays cast by brute force through the models' triangles, the poses against
// the world ellipsoids, and the dataset-level BOP files (camera.json,
// models_eval/, test_targets_bop19.json) against the files they summarise.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include "dataset/atomic_io.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/models.h"
#include "dataset/png_io.h"
#include "dataset/scene_io.h"
#include "dataset/verify.h"
#include "generator/config.h"
#include "generator/generator.h"
#include "renderer/renderer.h"
#include "tests/generator/ply_reader.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

// One tiny dataset for all tests of this file.
class GeneratedTiny : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test in its own process, several at once: one folder
    // per process.
    dir_ = new fs::path(fs::path(::testing::TempDir()) /
                        ("occ_gen_tiny_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    config_ = new GeneratorConfig(LoadPreset("tiny"));
    GenerateOptions o;
    o.out = dir_->string();
    o.threads = 2;
    Generate(*config_, o);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete config_;
  }
  static fs::path SceneDirOf(int s) { return SceneDir(*dir_, config_->split, s); }
  static fs::path* dir_;
  static GeneratorConfig* config_;
};
fs::path* GeneratedTiny::dir_ = nullptr;
GeneratorConfig* GeneratedTiny::config_ = nullptr;

TEST_F(GeneratedTiny, ManifestVerifiesWithSha256sum) {
  const std::string cmd = "cd '" + dir_->string() + "' && sha256sum -c --quiet MANIFEST.sha256";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(VerifyManifest(*dir_).ok());
}

TEST_F(GeneratedTiny, CountsAndBoxesAgreeWithTheMasks) {
  const SceneAnnotations a = ReadSceneAnnotations(SceneDirOf(0));
  ASSERT_EQ(a.gt.size(), static_cast<size_t>(config_->camera.views));
  for (const auto& [im, infos] : a.gt_info) {
    for (size_t g = 0; g < infos.size(); ++g) {
      const ImageGray8 mask = ReadPngGray8(MaskPath(SceneDirOf(0), im, g));
      const ImageGray8 vis = ReadPngGray8(MaskVisibPath(SceneDirOf(0), im, g));
      int64_t n_mask = 0, n_vis = 0;
      int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
      for (int v = 0; v < mask.height; ++v) {
        for (int u = 0; u < mask.width; ++u) {
          const bool m = mask.data[v * mask.width + u] != 0;
          const bool s = vis.data[v * vis.width + u] != 0;
          n_mask += m;
          n_vis += s;
          EXPECT_FALSE(s && !m) << "mask_visib outside mask at " << u << "," << v;
          if (s) {
            x0 = std::min(x0, u);
            y0 = std::min(y0, v);
            x1 = std::max(x1, u);
            y1 = std::max(y1, v);
          }
        }
      }
      const GtInfo& info = infos[g];
      EXPECT_EQ(info.px_count_valid, n_mask);
      EXPECT_EQ(info.px_count_visib, n_vis);
      EXPECT_GE(info.px_count_all, info.px_count_valid);
      if (info.px_count_all > 0) {
        EXPECT_DOUBLE_EQ(info.visib_fract, double(n_vis) / info.px_count_all);
      }
      if (n_vis > 0) {
        EXPECT_EQ(info.bbox_visib, (Box{x0, y0, x1 - x0, y1 - y0}));
      } else {
        EXPECT_EQ(info.bbox_visib, kNoBox);
      }
      EXPECT_DOUBLE_EQ(a.gt_ellipse.at(im)[g].visib_fract, info.visib_fract);
    }
  }
}

TEST_F(GeneratedTiny, AmodalMasksLieInsideTheirGtEllipses) {
  const SceneAnnotations a = ReadSceneAnnotations(SceneDirOf(0));
  int checked = 0;
  for (const auto& [im, ellipses] : a.gt_ellipse) {
    for (size_t g = 0; g < ellipses.size(); ++g) {
      if (!ellipses[g].ellipse) continue;
      // Pixel centres of a mask may stick out of the exact outline by at most
      // the half-diagonal of a pixel: test against the ellipse grown by 0.75.
      Ellipse grown = *ellipses[g].ellipse;
      grown.a += 0.75;
      grown.b += 0.75;
      const ImageGray8 mask = ReadPngGray8(MaskPath(SceneDirOf(0), im, g));
      for (int v = 0; v < mask.height; ++v)
        for (int u = 0; u < mask.width; ++u)
          if (mask.data[v * mask.width + u]) {
            EXPECT_LE(ImplicitValue(grown, Eigen::Vector2d(u, v)), 0)
                << "image " << im << " gt " << g << " pixel " << u << "," << v;
            ++checked;
          }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST_F(GeneratedTiny, PosesComposeToTheWorldEllipsoids) {
  const SceneAnnotations a = ReadSceneAnnotations(SceneDirOf(0));
  for (const auto& [im, poses] : a.gt) {
    const Camera& cam = a.camera.at(im).camera;
    for (size_t g = 0; g < poses.size(); ++g) {
      const InstanceEllipsoid& world = a.ellipsoids[a.gt_ellipse.at(im)[g].inst_id];
      EXPECT_EQ(world.obj_id, poses[g].obj_id);
      // R_m2w = R_w2c^T R_m2c, t_m2w = R_w2c^T (t_m2c - t_w2c).
      const Eigen::Matrix3d R = cam.R_w2c.transpose() * poses[g].R_m2c;
      const Eigen::Vector3d t = cam.R_w2c.transpose() * (poses[g].t_m2c - cam.t_w2c);
      // The model's MVEE (from models_info.json) under that pose.
      const ModelsInfo info = ReadModelsInfo(ModelsInfoPath(*dir_));
      const Ellipsoid& m = info.at(poses[g].obj_id).mvee;
      const Eigen::Vector3d c = R * m.center + t;
      EXPECT_LT((c - world.ellipsoid.center).norm(), 1e-6);
      const Eigen::Matrix3d A = R * m.ShapeMatrix() * R.transpose();
      EXPECT_LT((A - world.ellipsoid.ShapeMatrix()).norm(), 1e-6 * A.norm());
    }
  }
}

// A fine triangulation of an ellipsoid (its own code path: the GT ellipse
// comes from conic algebra, this silhouette from ray casting).
TriangleMesh EllipsoidMesh(const Ellipsoid& e, int rings = 200, int segs = 400) {
  TriangleMesh m;
  for (int i = 0; i <= rings; ++i) {
    const double th = kPi * i / rings;
    for (int k = 0; k < segs; ++k) {
      const double ph = 2 * kPi * k / segs;
      const Eigen::Vector3d u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                              std::cos(th));
      // Circumscribe rather than inscribe: vertices slightly outside so the
      // facets do not cut into the ellipsoid by more than ~1e-4 of its size.
      m.positions.push_back(e.center + e.R * e.axes.cwiseProduct(u) * 1.0001);
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int k = 0; k < segs; ++k) {
      const int a = i * segs + k, b = i * segs + (k + 1) % segs;
      m.triangles.emplace_back(a, a + segs, b);
      m.triangles.emplace_back(b, a + segs, b + segs);
    }
  return m;
}

TEST_F(GeneratedTiny, GtEllipseIsTheSilhouetteOfTheMveeRenderedAsGeometry) {
  const SceneAnnotations a = ReadSceneAnnotations(SceneDirOf(0));
  Renderer r;
  std::vector<int> handles;
  for (const InstanceEllipsoid& e : a.ellipsoids)
    handles.push_back(r.AddModel(EllipsoidMesh(e.ellipsoid)));
  int boundary_checked = 0;
  for (const auto& [im, ellipses] : a.gt_ellipse) {
    for (size_t g = 0; g < ellipses.size(); ++g) {
      if (!ellipses[g].ellipse) continue;
      RenderInstance ri;
      ri.model = handles[ellipses[g].inst_id];
      ri.label = 0;
      ri.bound = a.ellipsoids[ellipses[g].inst_id].ellipsoid;
      r.SetLayout({ri});
      ViewSpec spec;
      spec.camera = a.camera.at(im).camera;
      spec.width = config_->width;
      spec.height = config_->height;
      spec.want_rgb = false;
      const Frame f = r.Render(spec);
      const Ellipse& e = *ellipses[g].ellipse;
      Ellipse inner = e, outer = e;
      inner.a -= 1;
      inner.b -= 1;
      outer.a += 1;
      outer.b += 1;
      for (int v = 0; v < f.height; ++v)
        for (int u = 0; u < f.width; ++u) {
          const bool in = f.visible_label[v * f.width + u] == 0;
          const Eigen::Vector2d p(u, v);
          if (in) {
            EXPECT_LE(ImplicitValue(outer, p), 0) << u << "," << v;
          }
          if (inner.b > 0 && ImplicitValue(inner, p) <= 0) {
            EXPECT_TRUE(in) << u << "," << v;
          }
          if (std::abs(ImplicitValue(e, p)) < 0.1) ++boundary_checked;
        }
    }
  }
  EXPECT_GT(boundary_checked, 100);
}

// Möller-Trumbore: distance along the ray to the triangle, or -1.
double RayTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                   const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return -1;
  const Eigen::Vector3d s = o - a;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return -1;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return -1;
  return e2.dot(q) / det;
}

TEST_F(GeneratedTiny, DepthAgreesWithBruteForceRays) {
  const SceneAnnotations a = ReadSceneAnnotations(SceneDirOf(0));
  int checked = 0;
  for (const auto& [im, poses] : a.gt) {
    if (im % 3 != 0) continue;  // a few images suffice
    const Camera& cam = a.camera.at(im).camera;
    const ImageGray16 depth = ReadPngGray16(DepthPath(SceneDirOf(0), im));
    const double scale = a.camera.at(im).depth_scale;
    for (size_t g = 0; g < poses.size(); ++g) {
      const test::PlyModel ply = test::ReadPly(ModelPlyPath(*dir_, poses[g].obj_id));
      const ImageGray8 vis = ReadPngGray8(MaskVisibPath(SceneDirOf(0), im, g));
      int taken = 0;
      for (int i = 0; i < vis.width * vis.height && taken < 25; i += 7) {
        if (!vis.data[i]) continue;
        ++taken;
        const int u = i % vis.width, v = i / vis.width;
        // The ray in camera coordinates, the model in camera coordinates.
        const Eigen::Vector3d d = cam.K.inverse() * Eigen::Vector3d(u, v, 1);
        double best = 1e300;
        for (const auto& t : ply.triangles) {
          const auto P = [&](int k) {
            return Eigen::Vector3d(poses[g].R_m2c * ply.positions[t[k]] + poses[g].t_m2c);
          };
          const double s = RayTriangle(Eigen::Vector3d::Zero(), d, P(0), P(1), P(2));
          if (s > 0) best = std::min(best, s);
        }
        ASSERT_LT(best, 1e300) << "no hit at " << u << "," << v;
        // d has z = 1, so the ray parameter is z_c.
        EXPECT_NEAR(depth.data[i] * scale, best, 0.5 * scale + 1e-3 * best)
            << "image " << im << " pixel " << u << "," << v;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 20);
}

// Plain JSON, read without the dataset/ readers.
nlohmann::json RawJson(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return nlohmann::json::parse(in);
}

std::set<std::string> Keys(const nlohmann::json& j) {
  std::set<std::string> out;
  for (auto it = j.begin(); it != j.end(); ++it) out.insert(it.key());
  return out;
}

TEST_F(GeneratedTiny, CameraJsonIsEveryImagesCamera) {
  const nlohmann::json c = RawJson(*dir_ / "camera.json");
  EXPECT_EQ(Keys(c),
            (std::set<std::string>{"cx", "cy", "depth_scale", "fx", "fy", "height", "width"}));
  // Types as in BOP's camera.json files: the size integers, the rest floats.
  EXPECT_TRUE(c["width"].is_number_integer());
  EXPECT_TRUE(c["height"].is_number_integer());
  for (const char* k : {"cx", "cy", "depth_scale", "fx", "fy"})
    EXPECT_TRUE(c[k].is_number_float()) << k;
  // The config's camera: f = (width / 2) / tan(hfov / 2), the principal point
  // at the image centre in pixel-centre coordinates (SPEC section 2).
  EXPECT_EQ(c["width"].get<int>(), config_->width);
  EXPECT_EQ(c["height"].get<int>(), config_->height);
  const double f = 0.5 * config_->width / std::tan(0.5 * config_->hfov_deg * kPi / 180);
  EXPECT_NEAR(c["fx"].get<double>(), f, 1e-9 * f);
  EXPECT_NEAR(c["fy"].get<double>(), f, 1e-9 * f);
  EXPECT_DOUBLE_EQ(c["cx"].get<double>(), 0.5 * (config_->width - 1));
  EXPECT_DOUBLE_EQ(c["cy"].get<double>(), 0.5 * (config_->height - 1));
  // Every image of every scene: the same K and depth scale.
  const std::vector<double> K = {c["fx"].get<double>(),
                                 0,
                                 c["cx"].get<double>(),
                                 0,
                                 c["fy"].get<double>(),
                                 c["cy"].get<double>(),
                                 0,
                                 0,
                                 1};
  int images = 0;
  for (const auto& scene : fs::directory_iterator(*dir_ / config_->split)) {
    const nlohmann::json sc = RawJson(scene.path() / "scene_camera.json");
    for (auto it = sc.begin(); it != sc.end(); ++it) {
      const std::vector<double> cam_K = (*it)["cam_K"].get<std::vector<double>>();
      ASSERT_EQ(cam_K.size(), 9u);
      for (int k = 0; k < 9; ++k) EXPECT_DOUBLE_EQ(cam_K[k], K[k]) << it.key() << " " << k;
      EXPECT_DOUBLE_EQ((*it)["depth_scale"].get<double>(), c["depth_scale"].get<double>());
      ++images;
    }
  }
  EXPECT_EQ(images, config_->scenes * config_->camera.views);
}

TEST_F(GeneratedTiny, ModelsEvalIsModelsByteForByte) {
  std::set<std::string> models, eval;
  for (const auto& e : fs::directory_iterator(*dir_ / "models"))
    models.insert(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(*dir_ / "models_eval")) {
    eval.insert(e.path().filename().string());
    EXPECT_FALSE(fs::is_symlink(e.symlink_status())) << e.path();
    EXPECT_TRUE(e.is_regular_file()) << e.path();
  }
  EXPECT_EQ(eval, models);
  EXPECT_TRUE(models.count("models_info.json"));
  EXPECT_TRUE(models.count("obj_000001.ply"));
  const std::string manifest = ReadFileBytes(*dir_ / kManifestName);
  for (const std::string& name : models) {
    EXPECT_TRUE(ReadFileBytes(*dir_ / "models_eval" / name) ==
                ReadFileBytes(*dir_ / "models" / name))
        << name;
    EXPECT_NE(manifest.find("  models_eval/" + name + "\n"), std::string::npos) << name;
  }
  EXPECT_NE(manifest.find("  camera.json\n"), std::string::npos);
  EXPECT_NE(manifest.find("  test_targets_bop19.json\n"), std::string::npos);
}

// The order of bop_toolkit's enumerate_test_targets.py, from the scene
// files: scenes and images ascending, within an image the obj_ids as a Python
// dict's keys come (first GT of that object with visib_fract >= 0.1 in
// scene_gt.json order).
std::vector<std::tuple<int, int, int>> BopToolkitTargetOrder(const fs::path& dir,
                                                             const std::string& split) {
  std::vector<std::tuple<int, int, int>> out;
  std::vector<fs::path> scenes;
  for (const auto& e : fs::directory_iterator(dir / split)) scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  for (const fs::path& scene : scenes) {
    const int scene_id = std::stoi(scene.filename().string());
    const nlohmann::json gt = RawJson(scene / "scene_gt.json");
    const nlohmann::json info = RawJson(scene / "scene_gt_info.json");
    std::vector<int> ims;
    for (auto it = gt.begin(); it != gt.end(); ++it) ims.push_back(std::stoi(it.key()));
    std::sort(ims.begin(), ims.end());
    for (int im : ims) {
      std::vector<int> objs;
      const nlohmann::json& g = gt.at(std::to_string(im));
      for (size_t k = 0; k < g.size(); ++k) {
        const int obj = g[k]["obj_id"].get<int>();
        if (info.at(std::to_string(im))[k]["visib_fract"].get<double>() >= 0.1 &&
            std::find(objs.begin(), objs.end(), obj) == objs.end())
          objs.push_back(obj);
      }
      for (int obj : objs) out.emplace_back(scene_id, im, obj);
    }
  }
  return out;
}

struct CocoCheck {
  int annotations = 0, ignored = 0, truncated = 0;
};

// Every annotation of coco/instances_SPLIT.json against the written masks and
// scene_gt_info.json, as bop_toolkit's calc_gt_coco.py makes its own:
// bbox_obj the box of the in-image amodal mask (mask/) in whole pixels
// (x_max - x_min + 1), bbox the visible mask's, ignore for visib_fract < 0.1,
// iscrowd 0. `truncated` counts the GTs whose whole silhouette leaves the
// image (scene_gt_info's bbox_obj), where the two amodal boxes differ.
CocoCheck CheckCocoAgainstMasks(const fs::path& dir, const std::string& split) {
  CocoCheck c;
  const nlohmann::json coco = RawJson(dir / "coco" / ("instances_" + split + ".json"));
  std::map<int64_t, std::pair<int, int>> images;
  for (const nlohmann::json& im : coco["images"])
    images[im["id"].get<int64_t>()] = {im["scene_id"].get<int>(), im["im_id"].get<int>()};
  std::map<int, SceneAnnotations> scenes;
  for (const nlohmann::json& a : coco["annotations"]) {
    ++c.annotations;
    const auto [scene_id, im] = images.at(a["image_id"].get<int64_t>());
    const fs::path sdir = SceneDir(dir, split, scene_id);
    if (!scenes.count(scene_id)) scenes[scene_id] = ReadSceneAnnotations(sdir);
    const SceneAnnotations& s = scenes[scene_id];
    const auto& ells = s.gt_ellipse.at(im);
    size_t g = 0;
    while (g < ells.size() && ells[g].inst_id != a["inst_id"].get<int>()) ++g;
    EXPECT_LT(g, ells.size());
    if (g == ells.size()) continue;
    SCOPED_TRACE("scene " + std::to_string(scene_id) + " image " + std::to_string(im) + " GT " +
                 std::to_string(g));
    auto box_of = [](const ImageGray8& m) {
      int x0 = m.width, y0 = m.height, x1 = -1, y1 = -1;
      for (int v = 0; v < m.height; ++v)
        for (int u = 0; u < m.width; ++u)
          if (m.data[v * m.width + u]) {
            x0 = std::min(x0, u), x1 = std::max(x1, u);
            y0 = std::min(y0, v), y1 = std::max(y1, v);
          }
      return std::vector<int>{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
    };
    const ImageGray8 amodal = ReadPngGray8(MaskPath(sdir, im, g));
    const ImageGray8 visible = ReadPngGray8(MaskVisibPath(sdir, im, g));
    EXPECT_EQ(a["bbox_obj"].get<std::vector<int>>(), box_of(amodal));
    EXPECT_EQ(a["bbox"].get<std::vector<int>>(), box_of(visible));
    const GtInfo& info = s.gt_info.at(im)[g];
    const Box& whole = info.bbox_obj;
    if (whole[0] < 0 || whole[1] < 0 || whole[0] + whole[2] >= amodal.width ||
        whole[1] + whole[3] >= amodal.height)
      ++c.truncated;
    const bool ignore = info.visib_fract < 0.1;
    c.ignored += ignore;
    EXPECT_EQ(a["ignore"].get<int>(), ignore ? 1 : 0) << "visib_fract " << info.visib_fract;
    EXPECT_EQ(a["iscrowd"].get<int>(), 0);
  }
  return c;
}

TEST_F(GeneratedTiny, CocoIgnoreAndBoxesAreBopToolkits) {
  const CocoCheck c = CheckCocoAgainstMasks(*dir_, config_->split);
  EXPECT_GT(c.annotations, 0);
  EXPECT_GT(c.ignored, 0);  // tiny has GTs under 0.1 with visible pixels
  EXPECT_LT(c.ignored, c.annotations);
}

// tiny seen from 250 mm, with the distractors placed first: objects leave
// the image (the amodal boxes differ from scene_gt_info's) and an image's
// obj_ids come unsorted in scene_gt.json (8, 8, 2, 10), so the test targets'
// order is bop_toolkit's and not a sort.
TEST(GeneratedTruncated, CocoAmodalBoxesAndTargetOrderAreBopToolkits) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("occ_gen_trunc_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path cfg = dir.string() + ".json";
  std::ofstream(cfg) << R"({"preset": "tiny", "camera": {"radius_mm": [250, 250]},
      "layout": {"targets_first": false},
      "objects": [{"model": ["cup", "fruit", "teapot"], "role": "distractor", "count": [3, 3]},
                  {"model": "duck", "role": "target", "count": [1, 1], "size_mm": 110}]})";
  const GeneratorConfig config = LoadGeneratorConfig(cfg.string());
  GenerateOptions o;
  o.out = dir.string();
  o.threads = 2;
  Generate(config, o);
  const CocoCheck c = CheckCocoAgainstMasks(dir, config.split);
  EXPECT_GT(c.truncated, 0);
  const std::vector<std::tuple<int, int, int>> want = BopToolkitTargetOrder(dir, config.split);
  ASSERT_FALSE(want.empty());
  EXPECT_FALSE(std::is_sorted(want.begin(), want.end()));  // the case is exercised
  std::vector<std::tuple<int, int, int>> order;
  for (const nlohmann::json& e : RawJson(dir / "test_targets_bop19.json"))
    order.emplace_back(e["scene_id"].get<int>(), e["im_id"].get<int>(), e["obj_id"].get<int>());
  EXPECT_EQ(order, want);
  const VerifyReport r = VerifyDataset(dir, 2);
  EXPECT_TRUE(r.ok()) << r.Summary(100);
  fs::remove_all(dir);
  fs::remove(cfg);
}

TEST_F(GeneratedTiny, TestTargetsAreTheGtsTenPercentVisible) {
  ASSERT_EQ(config_->split, "test");
  // (scene, image, object) -> GTs with visib_fract >= 0.1, from the scene
  // files: the obj_id from scene_gt.json, visib_fract from scene_gt_info.json.
  std::map<std::tuple<int, int, int>, int> want;
  int below = 0;
  for (const auto& scene : fs::directory_iterator(*dir_ / config_->split)) {
    const int scene_id = std::stoi(scene.path().filename().string());
    const nlohmann::json gt = RawJson(scene.path() / "scene_gt.json");
    const nlohmann::json info = RawJson(scene.path() / "scene_gt_info.json");
    for (auto it = gt.begin(); it != gt.end(); ++it) {
      const nlohmann::json& gi = info.at(it.key());
      ASSERT_EQ(gi.size(), it->size());
      for (size_t g = 0; g < it->size(); ++g) {
        if (gi[g]["visib_fract"].get<double>() >= 0.1)
          ++want[{scene_id, std::stoi(it.key()), (*it)[g]["obj_id"].get<int>()}];
        else
          ++below;
      }
    }
  }
  ASSERT_FALSE(want.empty());
  const nlohmann::json t = RawJson(*dir_ / "test_targets_bop19.json");
  ASSERT_TRUE(t.is_array());
  std::vector<std::tuple<int, int, int>> order;
  std::map<std::tuple<int, int, int>, int> found;
  for (const nlohmann::json& e : t) {
    EXPECT_EQ(Keys(e), (std::set<std::string>{"im_id", "inst_count", "obj_id", "scene_id"}));
    const auto key =
        std::make_tuple(e["scene_id"].get<int>(), e["im_id"].get<int>(), e["obj_id"].get<int>());
    order.push_back(key);
    found[key] = e["inst_count"].get<int>();
  }
  EXPECT_EQ(found, want);
  EXPECT_EQ(order, BopToolkitTargetOrder(*dir_, config_->split));
  EXPECT_EQ(order.size(), found.size()) << "an entry twice";
  // The tiny preset has GTs under the threshold (one at 0.0996), so the rule
  // is exercised.
  EXPECT_GT(below, 0);
}

TEST(GeneratedTrain, NoTestTargetsForTheTrainSplit) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("occ_gen_train_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  GeneratorConfig c = LoadPreset("tiny");
  c.split = "train";
  c.camera.views = 2;
  GenerateOptions o;
  o.out = dir.string();
  o.threads = 2;
  Generate(c, o);
  EXPECT_FALSE(fs::exists(dir / "test_targets_bop19.json"));
  EXPECT_TRUE(fs::exists(dir / "train" / "000000" / "scene_gt_info.json"));
  EXPECT_TRUE(fs::is_regular_file(dir / "camera.json"));
  EXPECT_TRUE(fs::is_regular_file(dir / "models_eval" / "models_info.json"));
  const VerifyReport r = VerifyDataset(dir, 2);
  EXPECT_TRUE(r.ok()) << r.Summary(100);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace occ
