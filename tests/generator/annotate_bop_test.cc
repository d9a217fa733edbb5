// `occbench annotate --bop` (issue 15) as a user runs it, on BOP datasets
// made from a generated one: the generator's own ground truth is the
// independent truth the annotation must give back.
//
// The source is the `tiny` preset (one scene, 4 objects, 8 views) with
// occbench's files removed (scene_gt_ellipse.json, scene_gt_ellipsoid.json,
// the models' "mvee", dataset.json, MANIFEST.sha256) and, unless a test keeps
// them, cam_R_w2c / cam_t_w2c dropped from scene_camera.json; variants
// rewrite its files as real BOP datasets differ.
//
// Tolerances: the 1e-6 mm and 1e-6 px. The generator computes each
// MVEE from its model's vertices rounded to float, which is what the PLY
// files hold, so annotate recomputes it from the same points; what is left
// is the cameras recovered from the objects' poses.
#include <gtest/gtest.h>
#include <jpeglib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "dataset/bop_scene.h"
#include "dataset/dataset_info.h"
#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/ply_read.h"
#include "dataset/png_io.h"
#include "dataset/scene_io.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "tests/common/tiny_dataset.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;
using test::Occbench;
using test::Quote;
using test::RunResult;

constexpr double kMm = 1e-6, kPx = 1e-6;

void WriteJson(const fs::path& p, const Json& j) { std::ofstream(p) << j.dump() << "\n"; }
Json ReadJson(const fs::path& p) { return Json::parse(test::ReadText(p)); }

// Every file's path and hash: the source must be unchanged by annotate.
std::string TreeHash(const fs::path& dir) { return FormatManifest(ComputeManifest(dir)); }

// Generated(): the shared tiny dataset (tests/common/tiny_dataset.h), read
// only; MakeBop copies it.
class AnnotateBop : public ::testing::Test {
 protected:
  static fs::path Generated() { return test::TinyDataset(); }
  fs::path Scene(const fs::path& root) const { return root / "test" / "000000"; }

  // The generated dataset as a BOP dataset (see the top of the file).
  fs::path MakeBop(bool keep_cameras = false) {
    const fs::path bop = tmp_.path() / "bop";
    fs::copy(Generated(), bop, fs::copy_options::recursive);
    fs::remove(bop / "dataset.json");
    fs::remove(bop / "MANIFEST.sha256");
    fs::remove(Scene(bop) / "scene_gt_ellipse.json");
    fs::remove(Scene(bop) / "scene_gt_ellipsoid.json");
    Json info = ReadJson(bop / "models" / "models_info.json");
    for (auto& [k, v] : info.items()) v.erase("mvee");
    WriteJson(bop / "models" / "models_info.json", info);
    if (!keep_cameras) {
      Json cams = ReadJson(Scene(bop) / "scene_camera.json");
      for (auto& [k, v] : cams.items()) {
        v.erase("cam_R_w2c");
        v.erase("cam_t_w2c");
      }
      WriteJson(Scene(bop) / "scene_camera.json", cams);
    }
    return bop;
  }

  RunResult Annotate(const fs::path& bop, const std::string& extra = "") {
    return Occbench("annotate --bop " + Quote(bop.string()) + " --out " + Quote(Out().string()) +
                    " " + extra);
  }
  fs::path Out() const { return tmp_.path() / "out"; }

  // `occbench verify` accepts OUT as it accepts a generated dataset.
  void ExpectOutVerifies() {
    const RunResult v = Occbench("verify --data " + Quote(Out().string()));
    EXPECT_EQ(v.status, 0) << v.out;
  }

  // Nothing under OUT, no staging folder beside it.
  void ExpectNothingWritten() {
    EXPECT_FALSE(fs::exists(Out()));
    for (const auto& e : fs::directory_iterator(tmp_.path()))
      EXPECT_EQ(e.path().filename().string().find("out.tmp"), std::string::npos) << e.path();
  }

  // Each GT's inst_id and ellipse as the generator wrote them; `same_inst`
  // false: only the grouping (GTs with one inst_id here have one there).
  void ExpectSameEllipses(const SceneAnnotations& a, const SceneAnnotations& b) {
    ASSERT_EQ(a.gt_ellipse.size(), b.gt_ellipse.size());
    for (const auto& [im, list] : a.gt_ellipse) {
      const std::vector<GtEllipse>& other = b.gt_ellipse.at(im);
      ASSERT_EQ(list.size(), other.size());
      for (size_t g = 0; g < list.size(); ++g) {
        EXPECT_EQ(list[g].inst_id, other[g].inst_id) << "image " << im << " GT " << g;
        ASSERT_EQ(list[g].ellipse.has_value(), other[g].ellipse.has_value());
        if (!list[g].ellipse) continue;
        const Ellipse& x = *list[g].ellipse;
        const Ellipse& y = *other[g].ellipse;
        EXPECT_NEAR(x.cx, y.cx, kPx);
        EXPECT_NEAR(x.cy, y.cy, kPx);
        EXPECT_NEAR(x.a, y.a, kPx);
        EXPECT_NEAR(x.b, y.b, kPx);
        EXPECT_NEAR(x.theta, y.theta, kPx);
        EXPECT_NEAR(list[g].visib_fract, other[g].visib_fract, 1e-12);
      }
    }
  }

  // Ellipsoids in the first image's camera frame (world frames differ by
  // the choice of world).
  void ExpectSameEllipsoids(const SceneAnnotations& a, const SceneAnnotations& b) {
    ASSERT_EQ(a.ellipsoids.size(), b.ellipsoids.size());
    const Camera& ca = a.camera.begin()->second.camera;
    const Camera& cb = b.camera.begin()->second.camera;
    for (size_t k = 0; k < a.ellipsoids.size(); ++k) {
      const Ellipsoid& x = a.ellipsoids[k].ellipsoid;
      const Ellipsoid& y = b.ellipsoids[k].ellipsoid;
      EXPECT_EQ(a.ellipsoids[k].obj_id, b.ellipsoids[k].obj_id);
      EXPECT_LT((ca.ToCamera(x.center) - cb.ToCamera(y.center)).norm(), kMm) << "instance " << k;
      EXPECT_LT((x.axes - y.axes).cwiseAbs().maxCoeff(), kMm) << "instance " << k;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d u = ca.R_w2c * x.R.col(i), v = cb.R_w2c * y.R.col(i);
        EXPECT_GT(std::abs(u.dot(v)), 1 - 1e-6) << "instance " << k << " axis " << i;
      }
    }
  }

  Json Metrics(const fs::path& data, const std::string& tag) {
    const fs::path det = tmp_.path() / (tag + "-det.json"), est = tmp_.path() / (tag + "-est.json");
    const fs::path s2 = tmp_.path() / (tag + "-s2.json"), s3 = tmp_.path() / (tag + "-s3.json");
    const std::string d = " --data " + Quote(data.string());
    for (const std::string& cmd :
         {"detect" + d + " --method ellipse-unc --out " + Quote(det.string()),
          "score" + d + " --detections " + Quote(det.string()) + " --out " + Quote(s2.string()),
          "estimate" + d + " --detections " + Quote(det.string()) + " --method e-var --out " +
              Quote(est.string()),
          "score" + d + " --estimates " + Quote(est.string()) + " --out " + Quote(s3.string())}) {
      const RunResult r = Occbench(cmd);
      EXPECT_EQ(r.status, 0) << cmd << "\n" << r.out;
    }
    return {{"2d", ReadJson(s2)["metrics"]}, {"3d", ReadJson(s3)["metrics"]}};
  }

  test::TempFolder tmp_{"occ_annotate"};
};

TEST_F(AnnotateBop, RoundTripGivesTheGeneratorsGroundTruthAndMetrics) {
  const fs::path bop = MakeBop();
  const std::string before = TreeHash(bop);
  const RunResult r = Annotate(bop);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(TreeHash(bop), before) << "annotate changed its source";
  const SceneAnnotations want = ReadSceneAnnotations(Scene(Generated()));
  const SceneAnnotations got = ReadSceneAnnotations(Scene(Out()));
  ExpectSameEllipses(want, got);
  ExpectSameEllipsoids(want, got);
  ExpectOutVerifies();
  // The COCO export's regions and boxes as generate wrote them.
  const Json c0 = ReadJson(Generated() / "coco" / "instances_test.json");
  const Json c1 = ReadJson(Out() / "coco" / "instances_test.json");
  ASSERT_EQ(c0["annotations"].size(), c1["annotations"].size());
  for (size_t i = 0; i < c0["annotations"].size(); ++i) {
    const Json& x = c0["annotations"][i];
    const Json& y = c1["annotations"][i];
    for (const char* k : {"image_id", "category_id", "segmentation", "area", "bbox", "inst_id"})
      EXPECT_EQ(x[k], y[k]) << "annotation " << i << " " << k;
  }
  EXPECT_EQ(c0["images"], c1["images"]);
  const DatasetInfo info = ReadDatasetInfo(Out() / "dataset.json");
  EXPECT_EQ(info.source["kind"], "bop");
  EXPECT_EQ(info.source["scenes"]["0"]["cameras"], "derived");
  EXPECT_EQ(info.source["scenes"]["0"]["static"], true);
  EXPECT_LT(info.source["worst_disagreement_mm"].get<double>(), 1e-6);

  const Json m0 = Metrics(Generated(), "gen"), m1 = Metrics(Out(), "ann");
  for (const char* k : {"AP_star", "AP80", "MR_star", "MR80", "APtheta_star"})
    EXPECT_NEAR(m0["2d"][k].get<double>(), m1["2d"][k].get<double>(), 1e-9) << k;
  EXPECT_EQ(m0["3d"]["estimable"], m1["3d"]["estimable"]);
  EXPECT_EQ(m0["3d"]["estimated"], m1["3d"]["estimated"]);
  // The 2D metrics agree to rounding; the 3D ones to the estimator's stopping
  // rule: the annotated dataset's world is its first camera's frame, not the
  // generator's, and the solver stops at another point of the same minimum
  // (measured: O3D 6e-5 points, angle 9e-4 degrees, position 6e-6 mm apart).
  EXPECT_NEAR(m0["3d"]["O3D"].get<double>(), m1["3d"]["O3D"].get<double>(), 1e-3);
  EXPECT_NEAR(m0["3d"]["angle_deg"].get<double>(), m1["3d"]["angle_deg"].get<double>(), 5e-3);
  EXPECT_NEAR(m0["3d"]["position_mm"].get<double>(), m1["3d"]["position_mm"].get<double>(), 1e-4);
}

TEST_F(AnnotateBop, GivenCamerasAreKeptAndTheWorldIsTheirs) {
  const fs::path bop = MakeBop(/*keep_cameras=*/true);
  const RunResult r = Annotate(bop);
  ASSERT_EQ(r.status, 0) << r.out;
  const SceneAnnotations want = ReadSceneAnnotations(Scene(Generated()));
  const SceneAnnotations got = ReadSceneAnnotations(Scene(Out()));
  ExpectSameEllipses(want, got);
  for (size_t k = 0; k < want.ellipsoids.size(); ++k)
    EXPECT_LT((want.ellipsoids[k].ellipsoid.center - got.ellipsoids[k].ellipsoid.center).norm(),
              kMm);
  EXPECT_EQ(ReadDatasetInfo(Out() / "dataset.json").source["scenes"]["0"]["cameras"],
            "scene_camera");
}

// tiny's GTs are obj_ids 1, 6, 10, 10: keep the one of obj_id 6, GT 1.
TEST_F(AnnotateBop, ObjectsKeepsOnlyThoseGtsWithTheirMasks) {
  const fs::path bop = MakeBop();
  const RunResult r = Annotate(bop, "--objects 6");
  ASSERT_EQ(r.status, 0) << r.out;
  const SceneAnnotations want = ReadSceneAnnotations(Scene(Generated()));
  const SceneAnnotations got = ReadSceneAnnotations(Scene(Out()));
  ASSERT_EQ(got.ellipsoids.size(), 1u);
  EXPECT_EQ(got.ellipsoids[0].obj_id, 6);
  const Json info = ReadJson(Out() / "models" / "models_info.json");
  EXPECT_EQ(info.size(), 1u);
  EXPECT_TRUE(info.contains("6"));
  for (const auto& [im, list] : want.gt)
    for (size_t g = 0; g < list.size(); ++g) {
      if (list[g].obj_id != 6) continue;
      ASSERT_EQ(got.gt.at(im).size(), 1u);
      // The kept GT's masks are renamed to its new index 0.
      EXPECT_EQ(test::ReadText(MaskVisibPath(Scene(Out()), im, 0)),
                test::ReadText(MaskVisibPath(Scene(Generated()), im, int(g))));
      ASSERT_TRUE(got.gt_ellipse.at(im)[0].ellipse.has_value());
      EXPECT_NEAR(got.gt_ellipse.at(im)[0].ellipse->cx, want.gt_ellipse.at(im)[g].ellipse->cx, kPx);
    }
  ExpectOutVerifies();
}

TEST_F(AnnotateBop, SweepAnnotatesABopEntryOnceAndScoresIt) {
  const fs::path bop = MakeBop();
  const fs::path cfg = tmp_.path() / "sweep.json";
  WriteJson(cfg, {{"format", "occbench-sweep/1"},
                  {"name", "real"},
                  {"datasets", {{{"name", "real"}, {"bop", bop.string()}, {"split", "test"}}}},
                  {"detectors", {"ellipse-unc"}},
                  {"estimators", {"e-var"}},
                  {"view_ratios", {1}}});
  const fs::path out = tmp_.path() / "sweep";
  const RunResult r =
      Occbench("sweep --config " + Quote(cfg.string()) + " --out " + Quote(out.string()));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::is_regular_file(out / "data" / "real" / "MANIFEST.sha256"));
  const SceneAnnotations got = ReadSceneAnnotations(Scene(out / "data" / "real"));
  ExpectSameEllipses(ReadSceneAnnotations(Scene(Generated())), got);
  int results = 0;
  for (const auto& e : fs::directory_iterator(out / "results" / "real"))
    results += e.is_regular_file();
  EXPECT_EQ(results, 2);  // the 2D cell and the 3D cell
  const RunResult again =
      Occbench("sweep --config " + Quote(cfg.string()) + " --out " + Quote(out.string()));
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_EQ(again.out.find("ran     generate/real"), std::string::npos) << again.out;
}

TEST_F(AnnotateBop, SameBytesWhateverTheThreadCount) {
  const fs::path bop = MakeBop();
  ASSERT_EQ(Annotate(bop, "--threads 1").status, 0);
  const std::string one = test::ReadText(Out() / "MANIFEST.sha256");
  ASSERT_EQ(Annotate(bop, "--threads 2 --force").status, 0);
  EXPECT_EQ(test::ReadText(Out() / "MANIFEST.sha256"), one);
}

TEST_F(AnnotateBop, SeveralInstancesOfOneObjIdAreGroupedByPosition) {
  const fs::path bop = MakeBop();
  Json gt = ReadJson(Scene(bop) / "scene_gt.json");
  for (auto& [im, list] : gt.items())
    for (Json& g : list) g["obj_id"] = 1;
  WriteJson(Scene(bop) / "scene_gt.json", gt);
  const RunResult r = Annotate(bop);
  ASSERT_EQ(r.status, 0) << r.out;
  const SceneAnnotations want = ReadSceneAnnotations(Scene(Generated()));
  const SceneAnnotations got = ReadSceneAnnotations(Scene(Out()));
  ASSERT_EQ(got.ellipsoids.size(), want.ellipsoids.size());
  for (const InstanceEllipsoid& e : got.ellipsoids) EXPECT_EQ(e.obj_id, 1);
  for (const auto& [im, list] : want.gt_ellipse)
    for (size_t g = 0; g < list.size(); ++g)
      EXPECT_EQ(got.gt_ellipse.at(im)[g].inst_id, list[g].inst_id) << "image " << im;
  EXPECT_EQ(ReadDatasetInfo(Out() / "dataset.json").source["scenes"]["0"]["static"], true);
}

TEST_F(AnnotateBop, AMovingObjectMarksTheSceneNotStaticAndEstimateSaysSo) {
  const fs::path bop = MakeBop();
  // Images 4..7: the first GT's object 60 mm further along the world's y
  // (more than a quarter of its diameter: a second instance).
  const SceneAnnotations orig = ReadSceneAnnotations(Scene(Generated()));
  Json gt = ReadJson(Scene(bop) / "scene_gt.json");
  for (int im = 4; im < 8; ++im) {
    const Eigen::Vector3d d = orig.camera.at(im).camera.R_w2c * Eigen::Vector3d(0, 60, 0);
    Json& t = gt[std::to_string(im)][0]["cam_t_m2c"];
    for (int i = 0; i < 3; ++i) t[i] = t[i].get<double>() + d[i];
  }
  WriteJson(Scene(bop) / "scene_gt.json", gt);
  const RunResult r = Annotate(bop);
  ASSERT_EQ(r.status, 0) << r.out;
  const Json s = ReadDatasetInfo(Out() / "dataset.json").source["scenes"]["0"];
  EXPECT_EQ(s["static"], false);
  EXPECT_NE(s["note"].get<std::string>().find("moved"), std::string::npos) << s.dump();
  const SceneAnnotations got = ReadSceneAnnotations(Scene(Out()));
  EXPECT_EQ(got.ellipsoids.size(), orig.ellipsoids.size() + 1);
  // The other objects still agree with the generator.
  for (const auto& [im, list] : orig.gt_ellipse)
    for (size_t g = 1; g < list.size(); ++g)
      EXPECT_EQ(got.gt_ellipse.at(im)[g].inst_id, list[g].inst_id);
  const fs::path det = tmp_.path() / "det.json";
  ASSERT_EQ(Occbench("detect --data " + Quote(Out().string()) + " --method ellipse-unc --out " +
                     Quote(det.string()))
                .status,
            0);
  const RunResult e =
      Occbench("estimate --data " + Quote(Out().string()) + " --detections " + Quote(det.string()) +
               " --method e-var --out " + Quote((tmp_.path() / "est.json").string()));
  EXPECT_EQ(e.status, 0) << e.out;
  EXPECT_NE(e.out.find("scene 0"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("not static"), std::string::npos) << e.out;
}

void WriteJpeg(const fs::path& path, const ImageRgb8& im) {
  jpeg_compress_struct c;
  jpeg_error_mgr err;
  c.err = jpeg_std_error(&err);
  jpeg_create_compress(&c);
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  jpeg_stdio_dest(&c, f);
  c.image_width = im.width;
  c.image_height = im.height;
  c.input_components = 3;
  c.in_color_space = JCS_RGB;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, 90, TRUE);
  jpeg_start_compress(&c, TRUE);
  for (int y = 0; y < im.height; ++y) {
    JSAMPROW row = const_cast<JSAMPROW>(&im.data[size_t(y) * im.width * 3]);
    jpeg_write_scanlines(&c, &row, 1);
  }
  jpeg_finish_compress(&c);
  jpeg_destroy_compress(&c);
  std::fclose(f);
}

TEST_F(AnnotateBop, JpegImages) {
  const fs::path bop = MakeBop();
  for (int im = 0; im < 8; ++im) {
    const fs::path png = RgbPath(Scene(bop), im);
    WriteJpeg(fs::path(png).replace_extension(".jpg"), ReadPngRgb8(png));
    fs::remove(png);
  }
  const RunResult r = Annotate(bop);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::is_regular_file(Scene(Out()) / "rgb" / "000003.jpg"));
  const Json coco = ReadJson(Out() / "coco" / "instances_test.json");
  EXPECT_EQ(coco["images"][0]["file_name"], "test/000000/rgb/000000.jpg");
  EXPECT_EQ(coco["images"][0]["width"], 160);
  EXPECT_EQ(coco["images"][0]["height"], 120);
  ExpectSameEllipses(ReadSceneAnnotations(Scene(Generated())), ReadSceneAnnotations(Scene(Out())));
  // verify takes it as annotate wrote it (the JPEGs' sizes from their headers).
  ExpectOutVerifies();
  // ellipse-cnn reads PNG only: refused, naming the file and what it found.
  const std::string det = (tmp_.path() / "det.json").string();
  const RunResult c = Occbench("detect --method ellipse-cnn --data " + Quote(Out().string()) +
                               " --out " + Quote(det));
  EXPECT_EQ(c.status, 2) << c.out;
  EXPECT_NE(c.out.find("rgb/000000.png"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("rgb/000000.jpg"), std::string::npos) << c.out;
  EXPECT_FALSE(fs::exists(det));
}

TEST_F(AnnotateBop, GrayInsteadOfRgb) {
  const fs::path bop = MakeBop();
  fs::rename(Scene(bop) / "rgb", Scene(bop) / "gray");
  const RunResult r = Annotate(bop);
  ASSERT_EQ(r.status, 0) << r.out;
  const Json coco = ReadJson(Out() / "coco" / "instances_test.json");
  EXPECT_EQ(coco["images"][5]["file_name"], "test/000000/gray/000005.png");
  EXPECT_TRUE(fs::is_regular_file(Scene(Out()) / "gray" / "000005.png"));
  ExpectOutVerifies();
}

// A BOP dataset without depth (depth is optional in BOP): annotated; verify
// checks the scene without it; the mask-based detectors, which read depth,
// refuse with exit 2 naming the depth file; ellipse-cnn, on RGB, runs.
TEST_F(AnnotateBop, WithoutDepthAnnotatesVerifiesAndTheDetectorsSayWhatTheyNeed) {
  const fs::path bop = MakeBop();
  fs::remove_all(Scene(bop) / "depth");
  const RunResult r = Annotate(bop);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_FALSE(fs::exists(Scene(Out()) / "depth"));
  ExpectSameEllipses(ReadSceneAnnotations(Scene(Generated())), ReadSceneAnnotations(Scene(Out())));
  ExpectOutVerifies();
  const std::string det = (tmp_.path() / "det.json").string();
  const RunResult m =
      Occbench("detect --method maskfit --data " + Quote(Out().string()) + " --out " + Quote(det));
  EXPECT_EQ(m.status, 2) << m.out;
  EXPECT_NE(m.out.find("/depth/0000"), std::string::npos)
      << m.out;  // which image: the first that failed
  EXPECT_NE(m.out.find("read the depth image"), std::string::npos) << m.out;
  EXPECT_FALSE(fs::exists(det));
  // A generated dataset missing one depth image still fails verify.
  const fs::path gen = tmp_.path() / "gen-copy";
  fs::copy(Generated(), gen, fs::copy_options::recursive);
  fs::remove(DepthPath(Scene(gen), 3));
  const RunResult g = Occbench("verify --data " + Quote(gen.string()));
  EXPECT_NE(g.status, 0) << g.out;
  EXPECT_NE(g.out.find("depth/000003.png"), std::string::npos) << g.out;
}

TEST_F(AnnotateBop, AnImageLookingAwayHasNoEllipsesAndBboxVisibMinusOne) {
  const fs::path bop = MakeBop();
  // Image 3's camera turned 180 degrees about its y axis: every object is
  // behind it, invisible, bbox_visib [-1, -1, -1, -1].
  Eigen::Matrix3d Ry = Eigen::Matrix3d::Identity();
  Ry(0, 0) = Ry(2, 2) = -1;
  Json gt = ReadJson(Scene(bop) / "scene_gt.json");
  Json info = ReadJson(Scene(bop) / "scene_gt_info.json");
  for (size_t g = 0; g < gt["3"].size(); ++g) {
    Json& p = gt["3"][g];
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = p["cam_R_m2c"][i];
    for (int i = 0; i < 3; ++i) t[i] = p["cam_t_m2c"][i];
    R = Ry * R;
    t = Ry * t;
    for (int i = 0; i < 9; ++i) p["cam_R_m2c"][i] = R(i / 3, i % 3);
    for (int i = 0; i < 3; ++i) p["cam_t_m2c"][i] = t[i];
    info["3"][g] = {{"bbox_obj", {-1, -1, -1, -1}},
                    {"bbox_visib", {-1, -1, -1, -1}},
                    {"px_count_all", 0},
                    {"px_count_valid", 0},
                    {"px_count_visib", 0},
                    {"visib_fract", 0.0}};
    const ImageGray8 empty{160, 120, std::vector<uint8_t>(160 * 120, 0)};
    WritePng(MaskPath(Scene(bop), 3, int(g)), empty);
    WritePng(MaskVisibPath(Scene(bop), 3, int(g)), empty);
  }
  WriteJson(Scene(bop) / "scene_gt.json", gt);
  WriteJson(Scene(bop) / "scene_gt_info.json", info);
  const RunResult r = Annotate(bop);
  ASSERT_EQ(r.status, 0) << r.out;
  const SceneAnnotations want = ReadSceneAnnotations(Scene(Generated()));
  const SceneAnnotations got = ReadSceneAnnotations(Scene(Out()));
  for (const GtEllipse& e : got.gt_ellipse.at(3)) {
    EXPECT_FALSE(e.ellipse.has_value());
    EXPECT_FALSE(e.q.has_value());
    EXPECT_FALSE(e.s.has_value());
  }
  for (const auto& [im, list] : want.gt_ellipse)
    for (size_t g = 0; g < list.size(); ++g)
      EXPECT_EQ(got.gt_ellipse.at(im)[g].inst_id, list[g].inst_id) << "image " << im;
  EXPECT_EQ(ReadDatasetInfo(Out() / "dataset.json").source["scenes"]["0"]["static"], true);
  ExpectOutVerifies();
}

TEST_F(AnnotateBop, WithoutSceneGtInfoVisibilityComesFromTheMasks) {
  const fs::path bop = MakeBop();
  fs::remove(Scene(bop) / "scene_gt_info.json");
  const RunResult r = Annotate(bop);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(ReadDatasetInfo(Out() / "dataset.json").source["visibility"], "masks");
  const SceneAnnotations want = ReadSceneAnnotations(Scene(Generated()));
  const SceneAnnotations got = ReadSceneAnnotations(Scene(Out()));
  int compared = 0;
  for (const auto& [im, list] : want.gt_info)
    for (size_t g = 0; g < list.size(); ++g) {
      const GtInfo& w = list[g];
      const GtInfo& o = got.gt_info.at(im)[g];
      EXPECT_EQ(o.bbox_visib, w.bbox_visib);
      EXPECT_EQ(o.px_count_visib, w.px_count_visib);
      // Silhouettes inside the image: mask/ counts them whole.
      const bool inside = w.bbox_obj[0] >= 0 && w.bbox_obj[1] >= 0 &&
                          w.bbox_obj[0] + w.bbox_obj[2] < 160 &&
                          w.bbox_obj[1] + w.bbox_obj[3] < 120;
      if (!inside) continue;
      EXPECT_NEAR(o.visib_fract, w.visib_fract, 1e-12) << "image " << im << " GT " << g;
      ++compared;
    }
  EXPECT_GT(compared, 0);
}

TEST_F(AnnotateBop, WithoutSceneGtInfoOrMasksExitsTwoNamingTheFile) {
  const fs::path bop = MakeBop();
  fs::remove(Scene(bop) / "scene_gt_info.json");
  fs::remove_all(Scene(bop) / "mask");
  const std::string before = TreeHash(bop);
  const RunResult r = Annotate(bop);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("scene_gt_info.json"), std::string::npos) << r.out;
  ExpectNothingWritten();
  EXPECT_EQ(TreeHash(bop), before);
}

TEST_F(AnnotateBop, NoModelsExitsTwo) {
  const fs::path bop = MakeBop();
  fs::remove_all(bop / "models");
  const RunResult r = Annotate(bop);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("models_info.json"), std::string::npos) << r.out;
  ExpectNothingWritten();
}

TEST_F(AnnotateBop, AnUnreadablePlyExitsTwoNamingIt) {
  const fs::path bop = MakeBop();
  const fs::path ply = bop / "models" / "obj_000002.ply";
  fs::resize_file(ply, 300);  // the header and a few vertices
  const RunResult r = Annotate(bop);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("obj_000002.ply"), std::string::npos) << r.out;
  ExpectNothingWritten();
}

TEST_F(AnnotateBop, SceneGtImagesThatSceneCameraLacksExitTwo) {
  const fs::path bop = MakeBop();
  Json cams = ReadJson(Scene(bop) / "scene_camera.json");
  cams.erase("7");
  WriteJson(Scene(bop) / "scene_camera.json", cams);
  const RunResult r = Annotate(bop);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("scene_gt.json"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'7'"), std::string::npos) << r.out;
  ExpectNothingWritten();
}

TEST_F(AnnotateBop, CamerasForSomeImagesOnlyExitTwo) {
  const fs::path bop = MakeBop(/*keep_cameras=*/true);
  Json cams = ReadJson(Scene(bop) / "scene_camera.json");
  cams["2"].erase("cam_R_w2c");
  cams["2"].erase("cam_t_w2c");
  WriteJson(Scene(bop) / "scene_camera.json", cams);
  const RunResult r = Annotate(bop);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("2.cam_R_w2c"), std::string::npos) << r.out;
  ExpectNothingWritten();
}

// BOP ships models as ascii or binary PLY with normals, colours or texture
// coordinates, sometimes with extra elements before the vertices.
TEST(ReadPlyVertices, AsciiAndBinaryWithExtraPropertiesAndElements) {
  test::TempFolder tmp("occ_ply");
  const fs::path ascii = tmp.path() / "a.ply";
  std::ofstream(ascii) << "ply\nformat ascii 1.0\ncomment made by hand\n"
                          "element camera 1\nproperty float f\nproperty list uchar int ids\n"
                          "element vertex 2\nproperty float x\nproperty float nx\n"
                          "property double y\nproperty float z\nproperty uchar red\n"
                          "element face 0\nproperty list uchar int vertex_indices\nend_header\n"
                          "1.5 2 7 8\n1 0 2 3 255\n-4.25 1 5e2 6 0\n";
  const std::vector<Eigen::Vector3d> a = ReadPlyVertices(ascii);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(a[1], Eigen::Vector3d(-4.25, 500, 6));

  // Big endian: x, y, z as float, then a uchar.
  const fs::path big = tmp.path() / "b.ply";
  {
    std::ofstream f(big, std::ios::binary);
    f << "ply\r\nformat binary_big_endian 1.0\r\nelement vertex 1\r\nproperty float x\r\n"
         "property float y\r\nproperty float z\r\nproperty uchar alpha\r\nend_header\n";
    for (const float v : {1.0f, -2.0f, 0.5f}) {
      uint32_t u;
      std::memcpy(&u, &v, 4);
      const char b[4] = {char(u >> 24), char(u >> 16), char(u >> 8), char(u)};
      f.write(b, 4);
    }
    f.put(7);
  }
  const std::vector<Eigen::Vector3d> b = ReadPlyVertices(big);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0], Eigen::Vector3d(1, -2, 0.5));

  const fs::path no_z = tmp.path() / "c.ply";
  std::ofstream(no_z) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                         "property float y\nend_header\n1 2\n";
  try {
    ReadPlyVertices(no_z);
    ADD_FAILURE() << "no z accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_NE(std::string(e.what()).find("no property z"), std::string::npos) << e.what();
  }
  const fs::path truncated = tmp.path() / "d.ply";
  std::ofstream(truncated) << "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                              "property float x\nproperty float y\nproperty float z\n"
                              "end_header\n12345678";
  try {
    ReadPlyVertices(truncated);
    ADD_FAILURE() << "truncated file accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace occ
