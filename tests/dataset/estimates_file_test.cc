// occbench-estimates/1: round trips, strict reading, checks against a
// dataset's scenes.
#include "dataset/estimates_file.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <functional>

#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

const std::string kHash(64, 'a');

EstimatesFile Sample() {
  EstimatesFile f;
  f.method = "evar-kl";
  f.dataset = kHash;
  f.params = {{"views", 0}, {"view_ratio", 0.5}};
  f.views[0] = {0, 2, 4};
  f.views[3] = {1};
  EstimateEntry e;
  e.scene_id = 0;
  e.inst_id = 1;
  e.obj_id = 2;
  e.ellipsoid.center = Eigen::Vector3d(1.25, -3.5, 812.0625);
  e.ellipsoid.axes = Eigen::Vector3d(60.1, 40.7, 20.3);
  e.ellipsoid.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  e.views_used = {0, 2, 4};
  f.estimates.push_back(e);
  e.inst_id = 0;
  e.obj_id = 1;
  e.ellipsoid.center.x() = 1.0 / 3.0;  // needs all 17 digits
  f.estimates.push_back(e);
  FailedEstimate x;
  x.scene_id = 3;
  x.inst_id = 0;
  x.obj_id = 1;
  x.reason = "seen in 1 view, needs 3";
  x.views_used = {1};
  f.failed.push_back(x);
  return f;
}

TEST(EstimatesFile, RoundTripIsExact) {
  const EstimatesFile f = Sample();
  const std::string text = EncodeEstimates(f);
  const EstimatesFile g = DecodeEstimates(text, "e.json");
  EXPECT_EQ(g.method, f.method);
  EXPECT_EQ(g.dataset, f.dataset);
  EXPECT_EQ(g.params, f.params);
  EXPECT_EQ(g.views, f.views);
  ASSERT_EQ(g.estimates.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(g.estimates[i].scene_id, f.estimates[i].scene_id);
    EXPECT_EQ(g.estimates[i].inst_id, f.estimates[i].inst_id);
    EXPECT_EQ(g.estimates[i].obj_id, f.estimates[i].obj_id);
    EXPECT_EQ(g.estimates[i].ellipsoid.center, f.estimates[i].ellipsoid.center);
    EXPECT_EQ(g.estimates[i].ellipsoid.axes, f.estimates[i].ellipsoid.axes);
    EXPECT_EQ(g.estimates[i].ellipsoid.R, f.estimates[i].ellipsoid.R);
    EXPECT_EQ(g.estimates[i].views_used, f.estimates[i].views_used);
  }
  ASSERT_EQ(g.failed.size(), 1u);
  EXPECT_EQ(g.failed[0].reason, f.failed[0].reason);
  EXPECT_EQ(g.failed[0].views_used, f.failed[0].views_used);
  EXPECT_EQ(EncodeEstimates(g), text);  // bytes are stable
  // Valid JSON for any reader, one entry per line.
  const Json j = Json::parse(text);
  EXPECT_EQ(j["format"], "occbench-estimates/1");
  EXPECT_EQ(j["estimates"][0]["R"].size(), 9u);
}

TEST(EstimatesFile, WriteAndReadFile) {
  test::TempFolder dir;
  const auto path = dir.path() / "est.json";
  WriteEstimates(path, Sample());
  EXPECT_EQ(ReadEstimates(path).estimates.size(), 2u);
  EXPECT_EQ(test::Entries(dir.path()), std::vector<std::string>{"est.json"});
}

TEST(EstimatesFile, EmptyListsRoundTrip) {
  EstimatesFile f;
  f.method = "bbox-plus";
  f.dataset = kHash;
  const EstimatesFile g = DecodeEstimates(EncodeEstimates(f), "e.json");
  EXPECT_TRUE(g.estimates.empty());
  EXPECT_TRUE(g.failed.empty());
  EXPECT_TRUE(g.views.empty());
}

// Each edit of a valid file must be refused naming this field.
void ExpectBad(const std::function<void(Json&)>& edit, const std::string& field) {
  Json j = Json::parse(EncodeEstimates(Sample()));
  edit(j);
  try {
    DecodeEstimates(j.dump(), "bad.json");
    ADD_FAILURE() << "accepted; expected an error at " << field;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), "bad.json");
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(EstimatesFile, StrictReading) {
  ExpectBad([](Json& j) { j["format"] = "occbench-estimates/2"; }, "format");
  ExpectBad([](Json& j) { j["dataset"] = "abc"; }, "dataset");
  ExpectBad([](Json& j) { j.erase("estimates"); }, "estimates");
  ExpectBad([](Json& j) { j["extra"] = 1; }, "extra");
  ExpectBad([](Json& j) { j["estimates"][1]["axes"] = {1, 2, 3}; }, "estimates[1].axes");
  ExpectBad([](Json& j) { j["estimates"][0]["axes"] = {3, 2, 0}; }, "estimates[0].axes");
  ExpectBad([](Json& j) { j["estimates"][0]["axes"][0] = nullptr; }, "estimates[0].axes[0]");
  ExpectBad([](Json& j) { j["estimates"][0]["R"][0] = 2.0; }, "estimates[0].R");
  ExpectBad([](Json& j) { j["estimates"][0]["center"] = {1, 2}; }, "estimates[0].center");
  ExpectBad([](Json& j) { j["estimates"][0].erase("inst_id"); }, "estimates[0].inst_id");
  ExpectBad([](Json& j) { j["estimates"][0]["inst_id"] = -1; }, "estimates[0].inst_id");
  ExpectBad([](Json& j) { j["estimates"][0]["score"] = 1; }, "estimates[0].score");
  ExpectBad([](Json& j) { j["estimates"][0]["views_used"] = {2, 1}; }, "estimates[0].views_used");
  ExpectBad([](Json& j) { j["estimates"][1]["inst_id"] = 1; },
            "estimates[1].inst_id");  // duplicate instance
  ExpectBad([](Json& j) { j["failed"][0]["scene_id"] = 0; },
            "failed[0].inst_id");  // same instance as estimates[1]
  ExpectBad([](Json& j) { j["views"][1]["scene_id"] = 0; }, "views[1].scene_id");
  ExpectBad([](Json& j) { j["failed"][0].erase("reason"); }, "failed[0].reason");
}

TEST(EstimatesFile, NonCanonicalIsRefusedWhenWriting) {
  EstimatesFile f = Sample();
  f.estimates[0].ellipsoid.axes = Eigen::Vector3d(1, 2, 3);
  EXPECT_THROW(EncodeEstimates(f), Error);
}

// Found by fuzz_estimates (fuzz/corpus/fuzz_estimates/r-nearly-a-rotation.json):
// R off a rotation by less than the reader's 1e-5 was read as it stood and
// then refused by the writer (kFailure, "not canonical"). Read, it is the
// nearest rotation; exact rotations are kept bit for bit.
TEST(EstimatesFile, NearlyRotationIsReadAsTheNearestRotation) {
  const EstimatesFile f = Sample();
  Json j = Json::parse(EncodeEstimates(f));
  j["estimates"][0]["R"][0] = j["estimates"][0]["R"][0].get<double>() + 5e-6;
  const EstimatesFile g = DecodeEstimates(j.dump(), "near.json");
  const Eigen::Matrix3d& R = g.estimates[0].ellipsoid.R;
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR((R - f.estimates[0].ellipsoid.R).cwiseAbs().maxCoeff(), 0, 1e-5);
  EXPECT_EQ(g.estimates[1].ellipsoid.R, f.estimates[1].ellipsoid.R);
  const EstimatesFile h = DecodeEstimates(EncodeEstimates(g), "again.json");
  EXPECT_EQ(EncodeEstimates(h), EncodeEstimates(g));
}

SceneAnnotations TwoInstanceScene() {
  SceneAnnotations s;
  for (int i = 0; i < 2; ++i) {
    InstanceEllipsoid e;
    e.inst_id = i;
    e.obj_id = 1 + i;
    s.ellipsoids.push_back(e);
  }
  for (int im = 0; im < 5; ++im) s.camera[im] = ImageCamera();
  return s;
}

TEST(EstimatesFile, ChecksAgainstTheDataset) {
  std::map<int, SceneAnnotations> scenes{{0, TwoInstanceScene()}, {3, TwoInstanceScene()}};
  EstimatesFile f = Sample();
  EXPECT_NO_THROW(CheckEstimatesMatch(f, "e.json", kHash, scenes));
  auto expect_field = [&](const EstimatesFile& g, const std::string& field) {
    try {
      CheckEstimatesMatch(g, "e.json", kHash, scenes);
      ADD_FAILURE() << "accepted; expected " << field;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  expect_field(
      [&] {
        EstimatesFile g = f;
        g.dataset = std::string(64, 'b');
        return g;
      }(),
      "dataset");
  expect_field(
      [&] {
        EstimatesFile g = f;
        g.estimates[1].scene_id = 7;
        return g;
      }(),
      "estimates[1].scene_id");
  expect_field(
      [&] {
        EstimatesFile g = f;
        g.estimates[0].inst_id = 2;
        return g;
      }(),
      "estimates[0].inst_id");
  expect_field(
      [&] {
        EstimatesFile g = f;
        g.estimates[0].obj_id = 1;
        return g;
      }(),
      "estimates[0].obj_id");
  expect_field(
      [&] {
        EstimatesFile g = f;
        g.estimates[1].views_used = {9};
        return g;
      }(),
      "estimates[1].views_used");
  expect_field(
      [&] {
        EstimatesFile g = f;
        g.views[3] = {5};
        return g;
      }(),
      "views");
}

}  // namespace
}  // namespace occ
