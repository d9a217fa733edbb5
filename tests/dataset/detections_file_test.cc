// occbench-detections/1: round trips, strict validation naming the entry and
// the field, and the checks against a dataset.
#include "dataset/detections_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "util/error.h"

namespace occ {
namespace {

Detection Full() {
  Detection d;
  d.scene_id = 2;
  d.im_id = 5;
  d.obj_id = 1;
  d.score = 0.75;
  d.bbox = {10, 20, 30, 40};
  d.q = SquareFromBox(d.bbox);
  d.ellipse = Ellipse{28, 41, 30, 18, 0.3};
  d.offsets = OffsetsFromEllipse(*d.ellipse, *d.q);
  d.sigma = {{0.01, 0.02, 0.03, 0.04, 0.05, 0.06}};
  d.sigma_obs = 0.125;
  d.inst_id = 3;
  return d;
}

DetectionsFile Sample() {
  DetectionsFile f;
  f.method = "test";
  f.dataset = "abc";
  f.params = {{"k", 1}};
  f.detections.push_back(Full());
  Detection minimal;
  minimal.scene_id = 2;
  minimal.im_id = 6;
  minimal.obj_id = 2;
  minimal.score = 1;
  minimal.bbox = {1, 2, 3, 4};
  f.detections.push_back(minimal);
  return f;
}

// The error's field when decoding text fails with BadInput.
std::string FailField(const std::string& text) {
  try {
    DecodeDetections(text, "d.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), "d.json");
    return e.field();
  }
  ADD_FAILURE() << "no error for " << text;
  return "";
}

std::string Wrap(const std::string& entries, const std::string& format = kDetectionsFormat) {
  return "{\"format\": \"" + format +
         "\", \"method\": \"m\", \"dataset\": \"h\", \"detections\": [" + entries + "]}";
}

const char kOk[] =
    "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
    "\"bbox\": [0, 0, 4, 4]}";

TEST(DetectionsFile, RoundTripKeepsEveryField) {
  const DetectionsFile f = Sample();
  const std::string text = EncodeDetections(f);
  const DetectionsFile g = DecodeDetections(text, "x");
  EXPECT_EQ(EncodeDetections(g), text);
  ASSERT_EQ(g.detections.size(), 2u);
  const Detection& d = g.detections[0];
  EXPECT_EQ(d.scene_id, 2);
  EXPECT_EQ(d.im_id, 5);
  EXPECT_EQ(*d.inst_id, 3);
  EXPECT_EQ(d.ellipse->a, 30);
  EXPECT_EQ(d.sigma->at(5), 0.06);
  EXPECT_EQ(*d.sigma_obs, 0.125);
  EXPECT_EQ(g.params["k"], 1);
  EXPECT_FALSE(g.detections[1].ellipse || g.detections[1].offsets || g.detections[1].inst_id ||
               g.detections[1].sigma_obs);
  // One entry per line.
  EXPECT_NE(text.find("\n    {"), std::string::npos);
}

TEST(DetectionsFile, EllipseIsReturnedCanonical) {
  const std::string e =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4], \"ellipse\": [1, 2, 3, 5, 0]}";
  const DetectionsFile f = DecodeDetections(Wrap(e), "x");
  EXPECT_EQ(f.detections[0].ellipse->a, 5);
  EXPECT_EQ(f.detections[0].ellipse->b, 3);
  EXPECT_NEAR(f.detections[0].ellipse->theta, kPi / 2, 1e-15);
}

TEST(DetectionsFile, WrongFormatTag) {
  EXPECT_EQ(FailField(Wrap(kOk, "occbench-detections/2")), "format");
}

TEST(DetectionsFile, MissingFieldNamesEntry) {
  const std::string no_bbox = "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1}";
  EXPECT_EQ(FailField(Wrap(std::string(kOk) + ", " + no_bbox)), "detections[1].bbox");
  const std::string no_score =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"bbox\": [0,0,1,1]}";
  EXPECT_EQ(FailField(Wrap(no_score)), "detections[0].score");
  EXPECT_EQ(FailField("{\"format\": \"occbench-detections/1\", \"method\": "
                      "\"m\", \"dataset\": \"h\"}"),
            "detections");
}

TEST(DetectionsFile, NanAndNegativeAxes) {
  const std::string nan =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4], \"ellipse\": [1, 2, NaN, 1, 0]}";
  const std::string field = FailField(Wrap(std::string(kOk) + ", " + nan));
  EXPECT_NE(field.find("detections[1]"), std::string::npos) << field;
  EXPECT_NE(field.find("ellipse"), std::string::npos) << field;
  const std::string neg =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4], \"ellipse\": [1, 2, 3, -1, 0]}";
  EXPECT_EQ(FailField(Wrap(neg)), "detections[0].ellipse");
  const std::string neg_box =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, -4, 4]}";
  EXPECT_EQ(FailField(Wrap(neg_box)), "detections[0].bbox");
  const std::string big =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1e999, "
      "\"bbox\": [0, 0, 4, 4]}";
  EXPECT_NE(FailField(Wrap(big)).find("detections[0]"), std::string::npos);
}

TEST(DetectionsFile, UnknownKeysTypesAndDependencies) {
  const std::string typo =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4], \"sigmas\": [1, 1, 1, 1, 1, 1]}";
  EXPECT_EQ(FailField(Wrap(typo)), "detections[0].sigmas");
  const std::string str_id =
      "{\"scene_id\": \"0\", \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4]}";
  EXPECT_EQ(FailField(Wrap(str_id)), "detections[0].scene_id");
  const std::string no_q =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4], \"offsets\": [0, 0, 0, 0, 0, 0]}";
  EXPECT_EQ(FailField(Wrap(no_q)), "detections[0].Q");
  const std::string neg_sigma =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4], \"Q\": [2, 2, 5], "
      "\"offsets\": [0, 0, 0, 0, 0, 0], \"sigma\": [1, 1, -1, 1, 1, 1]}";
  EXPECT_EQ(FailField(Wrap(neg_sigma)), "detections[0].sigma");
  // Offsets 0 on Q (s = 1) are the circle of radius Ql / 2 = 2.5.
  const std::string other =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4], \"Q\": [2, 2, 5], \"ellipse\": [2, 2, 9, 9, 0],"
      "\"offsets\": [0, 0, 0, 0, 0, 0]}";
  EXPECT_EQ(FailField(Wrap(other)), "detections[0].offsets");
  const std::string same =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4], \"Q\": [2, 2, 5], "
      "\"ellipse\": [2, 2, 2.5, 2.5, 0], \"offsets\": [0, 0, 0, 0, 0, 0]}";
  EXPECT_NO_THROW(DecodeDetections(Wrap(same), "x"));
}

TEST(DetectionsFile, InscribedEllipseCoversThePixels) {
  // Pixels 10..14 by 20..22: box [10, 20, 4, 2] in BOP's convention.
  const Ellipse e = InscribedEllipse({10, 20, 4, 2});
  EXPECT_DOUBLE_EQ(e.cx, 12);
  EXPECT_DOUBLE_EQ(e.cy, 21);
  EXPECT_DOUBLE_EQ(e.a, 2.5);
  EXPECT_DOUBLE_EQ(e.b, 1.5);
  EXPECT_DOUBLE_EQ(e.theta, 0);
  Detection d;
  d.bbox = {10, 20, 4, 2};
  EXPECT_DOUBLE_EQ(DetectionEllipse(d).a, 2.5);
  d.q = Square{0, 0, 10};
  d.offsets = Offsets{0, 0, 0, 0, 0, 0};  // s = 1: a = b = Ql / 2
  EXPECT_NEAR(DetectionEllipse(d).a, 5, 1e-12);
  d.ellipse = Ellipse{1, 1, 3, 2, 0};
  EXPECT_EQ(DetectionEllipse(d).a, 3);
}

// A scene 0 with images 0 and 1; image 0 shows instances 0 (obj 1) and 1
// (obj 2), image 1 only instance 1.
std::map<int, SceneAnnotations> Scenes() {
  SceneAnnotations s;
  s.camera[0] = ImageCamera{};
  s.camera[1] = ImageCamera{};
  GtPose p1, p2;
  p1.obj_id = 1;
  p2.obj_id = 2;
  s.gt[0] = {p1, p2};
  s.gt[1] = {p2};
  GtEllipse e0, e1;
  e0.inst_id = 0;
  e1.inst_id = 1;
  s.gt_ellipse[0] = {e0, e1};
  s.gt_ellipse[1] = {e1};
  InstanceEllipsoid i0, i1;
  i0.inst_id = 0;
  i0.obj_id = 1;
  i1.inst_id = 1;
  i1.obj_id = 2;
  s.ellipsoids = {i0, i1};
  return {{0, s}};
}

std::string MatchField(const Detection& d, const std::string& hash = "h") {
  DetectionsFile f;
  f.dataset = "h";
  f.detections = {Detection{}, d};
  f.detections[0].obj_id = 1;
  try {
    CheckDetectionsMatch(f, "d.json", hash, Scenes());
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    return e.field();
  }
  return "";
}

TEST(DetectionsFile, MatchAgainstDataset) {
  Detection ok;
  ok.obj_id = 2;
  ok.inst_id = 1;
  EXPECT_EQ(MatchField(ok), "");
  EXPECT_EQ(MatchField(ok, "other"), "dataset");
  Detection d = ok;
  d.scene_id = 4;
  EXPECT_EQ(MatchField(d), "detections[1].scene_id");
  d = ok;
  d.im_id = 2;
  EXPECT_EQ(MatchField(d), "detections[1].im_id");
  d = ok;
  d.obj_id = 7;
  d.inst_id.reset();
  EXPECT_EQ(MatchField(d), "detections[1].obj_id");
  d = ok;
  d.obj_id = 1;  // instance 1 is object 2
  EXPECT_EQ(MatchField(d), "detections[1].obj_id");
  d = ok;
  d.im_id = 1;
  d.inst_id = 0;  // not shown in image 1
  d.obj_id = 1;
  EXPECT_EQ(MatchField(d), "detections[1].inst_id");
}

TEST(DetectionsFile, CategoryInsteadOfObjId) {
  DetectionsFile f = Sample();
  for (Detection& d : f.detections) {
    d.obj_id = 0;
    d.category = "cup";
  }
  const std::string text = EncodeDetections(f);
  EXPECT_EQ(text.find("obj_id"), std::string::npos) << text;
  const DetectionsFile g = DecodeDetections(text, "x");
  EXPECT_EQ(EncodeDetections(g), text);
  EXPECT_TRUE(CarriesCategories(g));
  EXPECT_FALSE(CarriesCategories(Sample()));
  EXPECT_EQ(g.detections[1].category, "cup");
  EXPECT_EQ(g.detections[1].obj_id, 0);
  // Writing both or neither is a bug in the writer.
  f.detections[1].obj_id = 3;
  EXPECT_THROW(EncodeDetections(f), Error);
  f.detections[1].obj_id = 0;
  f.detections[1].category.clear();
  EXPECT_THROW(EncodeDetections(f), Error);
}

TEST(DetectionsFile, ExactlyOneOfObjIdAndCategoryInOneFile) {
  const std::string cat =
      "{\"scene_id\": 0, \"im_id\": 0, \"category\": \"cup\", \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4]}";
  const std::string both =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 1, \"category\": \"cup\", "
      "\"score\": 1, \"bbox\": [0, 0, 4, 4]}";
  const std::string neither =
      "{\"scene_id\": 0, \"im_id\": 0, \"score\": 1, \"bbox\": [0, 0, 4, 4]}";
  const std::string empty =
      "{\"scene_id\": 0, \"im_id\": 0, \"category\": \"\", \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4]}";
  const std::string zero =
      "{\"scene_id\": 0, \"im_id\": 0, \"obj_id\": 0, \"score\": 1, "
      "\"bbox\": [0, 0, 4, 4]}";
  EXPECT_EQ(DecodeDetections(Wrap(cat + ", " + cat), "x").detections.size(), 2u);
  EXPECT_EQ(FailField(Wrap(std::string(kOk) + ", " + both)), "detections[1].category");
  EXPECT_EQ(FailField(Wrap(std::string(kOk) + ", " + neither)), "detections[1].obj_id");
  EXPECT_EQ(FailField(Wrap(empty)), "detections[0].category");
  EXPECT_EQ(FailField(Wrap(zero)), "detections[0].obj_id");
  // Mixed: the first entry that differs from detections[0].
  EXPECT_EQ(FailField(Wrap(std::string(kOk) + ", " + kOk + ", " + cat)), "detections[2].category");
  EXPECT_EQ(FailField(Wrap(cat + ", " + kOk)), "detections[1].obj_id");
}

std::string CategoryMatchField(const Detection& d) {
  DetectionsFile f;
  f.dataset = "h";
  Detection first;
  first.category = "duck";
  f.detections = {first, d};
  const std::map<int, std::string> cats = {{1, "duck"}, {2, "cup"}};
  try {
    CheckDetectionsMatch(f, "d.json", "h", Scenes(), &cats);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), "d.json");
    return e.field();
  }
  return "";
}

TEST(DetectionsFile, CategoriesMatchAgainstDataset) {
  Detection ok;
  ok.category = "cup";
  ok.inst_id = 1;  // object 2, a cup
  EXPECT_EQ(CategoryMatchField(ok), "");
  Detection d = ok;
  d.category = "spider";
  EXPECT_EQ(CategoryMatchField(d), "detections[1].category");
  d = ok;
  d.category = "duck";  // instance 1 is a cup
  EXPECT_EQ(CategoryMatchField(d), "detections[1].category");
  d.inst_id.reset();
  EXPECT_EQ(CategoryMatchField(d), "");
}

}  // namespace
}  // namespace occ
