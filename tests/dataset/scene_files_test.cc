// The BOP and occbench scene files: round trips, bytes, validation errors.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>

#include "dataset/atomic_io.h"
#include "dataset/bop_scene.h"
#include "dataset/ellipse_gt.h"
#include "dataset/layout.h"
#include "dataset/scene_io.h"
#include "tests/common/random_geometry.h"
#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

using test::RandomRotation;

// A scene with 12 images (so that "10" and "11" test numeric key order),
// 3 instances, the last image without any GT.
SceneAnnotations RandomScene(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  SceneAnnotations s;
  for (int inst = 0; inst < 3; ++inst) {
    InstanceEllipsoid e;
    e.inst_id = inst;
    e.obj_id = 1 + inst % 2;
    e.ellipsoid.center = Eigen::Vector3d(U(rng), U(rng), U(rng)) * 100;
    e.ellipsoid.axes = Eigen::Vector3d(60, 40, 20) * (0.5 + U(rng));
    e.ellipsoid.R = RandomRotation(rng);
    s.ellipsoids.push_back(e);
  }
  for (int im = 0; im < 12; ++im) {
    ImageCamera c;
    c.camera.K << 500 + U(rng), 0, 320.5, 0, 501, 240.25, 0, 0, 1;
    c.camera.R_w2c = RandomRotation(rng);
    c.camera.t_w2c = Eigen::Vector3d(U(rng), U(rng), 800 + U(rng));
    c.depth_scale = 0.1;
    s.camera[im] = c;
    auto& gt = s.gt[im];
    auto& info = s.gt_info[im];
    auto& ell = s.gt_ellipse[im];
    const int n = im == 11 ? 0 : 3;
    for (int g = 0; g < n; ++g) {
      const int inst = (g + im) % 3;
      gt.push_back({s.ellipsoids[inst].obj_id, RandomRotation(rng),
                    Eigen::Vector3d(U(rng), U(rng), U(rng)) * 1000});
      GtInfo gi;
      gi.bbox_obj = {10 + g, 20, 30, 40};
      gi.bbox_visib = g == 2 ? kNoBox : Box{12, 22, 5, 7};
      gi.px_count_all = 1000 + g;
      gi.px_count_valid = 900;
      gi.px_count_visib = g == 2 ? 0 : 35;
      gi.visib_fract = double(gi.px_count_visib) / gi.px_count_all;
      info.push_back(gi);
      GtEllipse ge;
      ge.inst_id = inst;
      ge.visib_fract = gi.visib_fract;
      if (g != 1) ge.ellipse = Ellipse{100.25, 200.5, 30, 10, 0.3 - 0.5 * g};
      if (g != 2) ge.q = Square{14.5, 25.5, std::hypot(5.0, 7.0)};
      if (ge.ellipse && ge.q) ge.s = ge.q->l / (2 * std::hypot(30.0, 10.0));
      ell.push_back(ge);
    }
  }
  return s;
}

void ExpectSame(const SceneAnnotations& a, const SceneAnnotations& b) {
  ASSERT_EQ(a.camera.size(), b.camera.size());
  for (const auto& [im, c] : a.camera) {
    const ImageCamera& d = b.camera.at(im);
    EXPECT_EQ(c.camera.K, d.camera.K);
    EXPECT_EQ(c.camera.R_w2c, d.camera.R_w2c);
    EXPECT_EQ(c.camera.t_w2c, d.camera.t_w2c);
    EXPECT_EQ(c.depth_scale, d.depth_scale);
  }
  for (const auto& [im, list] : a.gt) {
    ASSERT_EQ(list.size(), b.gt.at(im).size());
    for (size_t g = 0; g < list.size(); ++g) {
      EXPECT_EQ(list[g].obj_id, b.gt.at(im)[g].obj_id);
      EXPECT_EQ(list[g].R_m2c, b.gt.at(im)[g].R_m2c);  // exact: round trip
      EXPECT_EQ(list[g].t_m2c, b.gt.at(im)[g].t_m2c);
      const GtInfo& x = a.gt_info.at(im)[g];
      const GtInfo& y = b.gt_info.at(im)[g];
      EXPECT_EQ(x.bbox_obj, y.bbox_obj);
      EXPECT_EQ(x.bbox_visib, y.bbox_visib);
      EXPECT_EQ(x.px_count_all, y.px_count_all);
      EXPECT_EQ(x.px_count_valid, y.px_count_valid);
      EXPECT_EQ(x.px_count_visib, y.px_count_visib);
      EXPECT_EQ(x.visib_fract, y.visib_fract);
      const GtEllipse& e = a.gt_ellipse.at(im)[g];
      const GtEllipse& f = b.gt_ellipse.at(im)[g];
      EXPECT_EQ(e.inst_id, f.inst_id);
      ASSERT_EQ(e.ellipse.has_value(), f.ellipse.has_value());
      if (e.ellipse) {
        EXPECT_EQ(e.ellipse->cx, f.ellipse->cx);
        EXPECT_EQ(e.ellipse->theta, f.ellipse->theta);
      }
      ASSERT_EQ(e.q.has_value(), f.q.has_value());
      if (e.q) {
        EXPECT_EQ(e.q->l, f.q->l);
      }
      EXPECT_EQ(e.s, f.s);
      EXPECT_EQ(e.visib_fract, f.visib_fract);
    }
  }
  ASSERT_EQ(a.ellipsoids.size(), b.ellipsoids.size());
  for (size_t i = 0; i < a.ellipsoids.size(); ++i) {
    EXPECT_EQ(a.ellipsoids[i].obj_id, b.ellipsoids[i].obj_id);
    EXPECT_EQ(a.ellipsoids[i].ellipsoid.R, b.ellipsoids[i].ellipsoid.R);
    EXPECT_EQ(a.ellipsoids[i].ellipsoid.axes, b.ellipsoids[i].ellipsoid.axes);
  }
}

TEST(SceneFiles, RoundTripIsExactAndBytesAreStable) {
  test::TempFolder dir;
  const SceneAnnotations s = RandomScene(1);
  WriteSceneAnnotations(dir.path(), s);
  const SceneAnnotations back = ReadSceneAnnotations(dir.path());
  ExpectSame(s, back);
  // Writing what was read gives the same bytes.
  test::TempFolder again;
  WriteSceneAnnotations(again.path(), back);
  for (const char* name : {kSceneCameraName, kSceneGtName, kSceneGtInfoName, kSceneGtEllipseName,
                           kSceneGtEllipsoidName}) {
    EXPECT_EQ(ReadFileBytes(dir.path() / name), ReadFileBytes(again.path() / name)) << name;
  }
}

TEST(SceneFiles, ImageKeysAreInNumericOrderOnePerLine) {
  const std::string text = EncodeSceneCamera(RandomScene(2).camera);
  size_t prev = 0;
  for (int im = 0; im < 12; ++im) {
    const std::string key = "\n  \"" + std::to_string(im) + "\": {";
    const size_t at = text.find(key);
    ASSERT_NE(at, std::string::npos) << im;
    EXPECT_GT(at + 1, prev);
    prev = at + 1;
  }
  EXPECT_EQ(text.substr(0, 2), "{\n");
  EXPECT_EQ(text.substr(text.size() - 2), "}\n");
}

TEST(SceneFiles, BopLayoutOfOneGtEntry) {
  SceneGt gt;
  gt[7] = {GtPose{3, Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, -2.5, 300)}};
  EXPECT_EQ(EncodeSceneGt(gt),
            "{\n  \"7\": [{\"cam_R_m2c\":[1.0,0.0,0.0,0.0,1.0,0.0,0.0,0.0,1.0],"
            "\"cam_t_m2c\":[1.0,-2.5,300.0],\"obj_id\":3}]\n}\n");
  SceneGtInfo info;
  info[0] = {GtInfo{{1, 2, 3, 4}, kNoBox, 10, 9, 0, 0.0}};
  EXPECT_EQ(EncodeSceneGtInfo(info),
            "{\n  \"0\": [{\"bbox_obj\":[1,2,3,4],\"bbox_visib\":[-1,-1,-1,-1],"
            "\"px_count_all\":10,\"px_count_valid\":9,\"px_count_visib\":0,"
            "\"visib_fract\":0.0}]\n}\n");
}

TEST(SceneFiles, RowMajorMatricesAndMillimetres) {
  ImageCamera c;
  c.camera.K << 1, 2, 3, 0, 5, 6, 0, 0, 1;
  SceneCamera cams{{0, c}};
  const std::string text = EncodeSceneCamera(cams);
  EXPECT_NE(text.find("\"cam_K\":[1.0,2.0,3.0,0.0,5.0,6.0,0.0,0.0,1.0]"), std::string::npos);
  EXPECT_EQ(DecodeSceneCamera(text, "c.json").at(0).camera.K, c.camera.K);
}

// Expects BadInput naming the file and a field containing `field`.
void ExpectBad(const std::function<void()>& f, const std::string& file, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one about " << field;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput) << e.what();
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos);
  }
}

const char kGoodGt[] =
    "{\"0\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], \"cam_t_m2c\": [0,0,500], "
    "\"obj_id\": 1}]}";

TEST(SceneFiles, BadInputNamesFileAndField) {
  const std::string f = "/data/train/000000/scene_gt.json";
  EXPECT_NO_THROW(DecodeSceneGt(kGoodGt, f));
  auto gt = [&](const std::string& text) { return [text, f] { DecodeSceneGt(text, f); }; };
  // Missing field.
  ExpectBad(gt("{\"0\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], \"obj_id\": 1}]}"), f,
            "0[0].cam_t_m2c");
  // Wrong type and wrong length.
  ExpectBad(gt("{\"0\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], "
               "\"cam_t_m2c\": \"far\", \"obj_id\": 1}]}"),
            f, "0[0].cam_t_m2c");
  ExpectBad(gt("{\"0\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0], "
               "\"cam_t_m2c\": [0,0,1], \"obj_id\": 1}]}"),
            f, "0[0].cam_R_m2c");
  ExpectBad(gt("{\"0\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], "
               "\"cam_t_m2c\": [0,0,1], \"obj_id\": 1.5}]}"),
            f, "0[0].obj_id");
  // Not a rotation.
  ExpectBad(gt("{\"0\": [{\"cam_R_m2c\": [2,0,0,0,1,0,0,0,1], "
               "\"cam_t_m2c\": [0,0,1], \"obj_id\": 1}]}"),
            f, "0[0].cam_R_m2c");
  // NaN as Python's json.dump writes it, an overflowing number, null.
  ExpectBad(gt("{\"0\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], "
               "\"cam_t_m2c\": [0,NaN,1], \"obj_id\": 1}]}"),
            f, "0[0].cam_t_m2c[1]");
  ExpectBad(gt("{\"0\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], "
               "\"cam_t_m2c\": [0,1e999,1], \"obj_id\": 1}]}"),
            f, "0[0].cam_t_m2c[1]");
  ExpectBad(gt("{\"0\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], "
               "\"cam_t_m2c\": [0,null,1], \"obj_id\": 1}]}"),
            f, "0[0].cam_t_m2c");
  // Keys that are not image ids; a second GT entry that is not an object.
  ExpectBad(gt("{\"first\": []}"), f, "first");
  ExpectBad(gt("{\"01\": []}"), f, "01");
  ExpectBad(gt("{\"3\": [{\"cam_R_m2c\": [1,0,0,0,1,0,0,0,1], "
               "\"cam_t_m2c\": [0,0,1], \"obj_id\": 1}, 7]}"),
            f, "3[1]");
  ExpectBad(gt("[]"), f, "");
}

TEST(SceneFiles, BadInputInEveryFile) {
  const std::string f = "x.json";
  ExpectBad(
      [&] {
        DecodeSceneCamera(
            "{\"0\": {\"cam_K\": [1,0,0,0,1,0,0,0,1], "
            "\"cam_R_w2c\": [1,0,0,0,1,0,0,0,1], "
            "\"cam_t_w2c\": [0,0,0]}}",
            f);
      },
      f, "0.depth_scale");
  ExpectBad(
      [&] {
        DecodeSceneCamera(
            "{\"0\": {\"cam_K\": [1,0,0,0,1,0,0,1,1], "
            "\"cam_R_w2c\": [1,0,0,0,1,0,0,0,1], "
            "\"cam_t_w2c\": [0,0,0], \"depth_scale\": 1}}",
            f);
      },
      f, "0.cam_K");
  ExpectBad(
      [&] {
        DecodeSceneGtInfo(
            "{\"0\": [{\"bbox_obj\": [1,2,3], \"bbox_visib\": "
            "[1,2,3,4], \"px_count_all\": 1, \"px_count_valid\": 1, "
            "\"px_count_visib\": 1, \"visib_fract\": 1}]}",
            f);
      },
      f, "0[0].bbox_obj");
  ExpectBad(
      [&] {
        DecodeSceneGtInfo(
            "{\"0\": [{\"bbox_obj\": [1,2,3,4], \"bbox_visib\": "
            "[1,2,3,4], \"px_count_all\": 1, \"px_count_valid\": 1, "
            "\"px_count_visib\": 1, \"visib_fract\": 1.5}]}",
            f);
      },
      f, "0[0].visib_fract");
  ExpectBad(
      [&] {
        DecodeSceneGtEllipse(
            "{\"0\": [{\"Q\": null, \"ellipse\": [1,2,3,4,0], "
            "\"inst_id\": 0, \"s\": null, \"visib_fract\": 0}]}",
            f);
      },
      f, "0[0].ellipse");  // a < b
  ExpectBad(
      [&] {
        DecodeSceneGtEllipse(
            "{\"0\": [{\"Q\": null, \"ellipse\": null, "
            "\"inst_id\": 0, \"visib_fract\": 0}]}",
            f);
      },
      f, "0[0].s");
  ExpectBad(
      [&] {
        DecodeSceneGtEllipsoid(
            "[{\"R\": [1,0,0,0,1,0,0,0,1], \"axes\": [3,2,1], "
            "\"center\": [0,0,0], \"inst_id\": 1, "
            "\"obj_id\": 1}]",
            f);
      },
      f, "[0].inst_id");
  ExpectBad(
      [&] {
        DecodeSceneGtEllipsoid(
            "[{\"R\": [1,0,0,0,1,0,0,0,1], \"axes\": [1,2,3], "
            "\"center\": [0,0,0], \"inst_id\": 0, "
            "\"obj_id\": 1}]",
            f);
      },
      f, "[0].axes");
}

TEST(SceneFiles, CrossFileInconsistencyIsReported) {
  test::TempFolder dir;
  SceneAnnotations s = RandomScene(3);
  WriteSceneAnnotations(dir.path(), s);
  // Drop one ellipse entry of image 4 on disk.
  SceneGtEllipse ell = s.gt_ellipse;
  ell[4].pop_back();
  WriteFile(dir.path() / kSceneGtEllipseName, EncodeSceneGtEllipse(ell));
  ExpectBad([&] { ReadSceneAnnotations(dir.path()); }, (dir.path() / kSceneGtEllipseName).string(),
            "4");
  // An inst_id whose obj_id disagrees with scene_gt.
  ell = s.gt_ellipse;
  const int obj = s.gt.at(2)[0].obj_id;
  ell[2][0].inst_id = s.ellipsoids[0].obj_id != obj ? 0 : 1;
  ASSERT_NE(s.ellipsoids[ell[2][0].inst_id].obj_id, obj);
  WriteFile(dir.path() / kSceneGtEllipseName, EncodeSceneGtEllipse(ell));
  ExpectBad([&] { ReadSceneAnnotations(dir.path()); }, (dir.path() / kSceneGtEllipseName).string(),
            "2[0].inst_id");
  // Writing inconsistent annotations is refused before any file is written.
  test::TempFolder empty;
  s.gt_info.erase(5);
  EXPECT_THROW(WriteSceneAnnotations(empty.path(), s), Error);
  EXPECT_TRUE(test::Entries(empty.path()).empty());
}

TEST(SceneFiles, WritersRefuseNonFiniteValues) {
  SceneGt gt;
  gt[0] = {GtPose{1, Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, std::nan(""), 1)}};
  try {
    EncodeSceneGt(gt);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kFailure);
    EXPECT_EQ(e.field(), "0[0].cam_t_m2c");
  }
  SceneGtEllipse ell;
  ell[0] = {GtEllipse{0, std::nullopt, std::nullopt, std::nullopt, std::nan("")}};
  EXPECT_THROW(EncodeSceneGtEllipse(ell), Error);
}

}  // namespace
}  // namespace occ
