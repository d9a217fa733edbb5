// occbench verify on a generated tiny dataset: a fresh one passes; each kind
// of damage (a mask's pixels or bytes, a JSON field, a deleted file, a stray
// file, an unknown member, an unsorted manifest, camera.json, models_eval/
// and test_targets_bop19.json changed) is reported naming the file, and the
// command exits 2.
#include "dataset/verify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "dataset/atomic_io.h"
#include "dataset/bop_scene.h"
#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/png_io.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "tests/common/tiny_dataset.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

// occbench verify --data DATA, stdout and stderr apart.
test::RunResult RunVerify(const fs::path& data) {
  return test::Occbench("verify --data " + test::Quote(data.string()), test::kTimeoutS,
                        test::Stderr::kApart);
}

class VerifyTiny : public ::testing::Test {
 protected:
  // A copy of the shared tiny dataset (tests/common/tiny_dataset.h) to
  // damage.
  void SetUp() override {
    data_ = work_.path() / "tiny";
    fs::copy(Pristine(), data_, fs::copy_options::recursive);
    scene_ = data_ / "test" / "000000";
  }
  static fs::path Pristine() { return test::TinyDataset(); }

  // True when some problem names `file` (and, if given, a field or message
  // containing `what`).
  static bool Names(const VerifyReport& r, const fs::path& file, const std::string& what = "") {
    return std::any_of(r.problems.begin(), r.problems.end(), [&](auto& p) {
      return fs::path(p.file) == file && (what.empty() || p.field.find(what) != std::string::npos ||
                                          p.message.find(what) != std::string::npos);
    });
  }
  std::string Dump(const VerifyReport& r) { return r.Summary(1000); }

  // verify from the command line: exit 2 and stderr naming the file.
  void ExpectCliNames(const fs::path& file) {
    const test::RunResult r = RunVerify(data_);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
  }

  test::TempFolder work_;
  fs::path data_, scene_;
};

TEST_F(VerifyTiny, FreshDatasetPasses) {
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(r.ok()) << Dump(r);
  // Counts from the files themselves.
  int64_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(data_))
    files += e.is_regular_file() && e.path().filename() != kManifestName;
  const SceneGt gt = ReadSceneGt(scene_ / kSceneGtName);
  int64_t masks = 0;
  for (const auto& [im, poses] : gt) masks += poses.size();
  EXPECT_EQ(r.files, files);
  EXPECT_EQ(r.scenes, 1);
  EXPECT_EQ(r.images, 8);  // the tiny preset's views
  EXPECT_EQ(r.masks, masks);
  EXPECT_GT(masks, 8);

  const test::RunResult v = RunVerify(data_);
  EXPECT_EQ(v.status, 0) << v.err;
  EXPECT_NE(v.out.find("ok:"), std::string::npos) << v.out;
  EXPECT_EQ(std::count(v.out.begin(), v.out.end(), '\n'), 1) << v.out;
}

TEST_F(VerifyTiny, SameReportWithOneThread) {
  fs::remove(scene_ / "mask" / "000002_000001.png");
  const VerifyReport a = VerifyDataset(data_, 1), b = VerifyDataset(data_, 0);
  EXPECT_EQ(a.Summary(1000), b.Summary(1000));
}

TEST_F(VerifyTiny, MaskPixelChangedIsReported) {
  // One background pixel of a visible mask set: the PNG stays valid, its
  // count and (maybe) box no longer match scene_gt_info.json.
  const fs::path mask = MaskVisibPath(scene_, 3, 0);
  ImageGray8 m = ReadPngGray8(mask);
  size_t i = 0;
  while (m.data[i] != 0) ++i;
  m.data[i] = 255;
  WriteFile(mask, EncodePng(m));
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(Names(r, mask, "px_count_visib")) << Dump(r);
  EXPECT_TRUE(Names(r, mask, "MANIFEST.sha256")) << Dump(r);
  ExpectCliNames(mask);
}

TEST_F(VerifyTiny, MaskByteChangedIsReported) {
  const fs::path mask = MaskPath(scene_, 1, 1);
  std::string bytes = ReadFileBytes(mask);
  bytes[bytes.size() / 2] ^= 0x5a;
  WriteFile(mask, bytes);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, mask, "MANIFEST.sha256")) << Dump(r);
  ExpectCliNames(mask);
}

TEST_F(VerifyTiny, JsonFieldChangedIsReported) {
  // A valid number that disagrees with scene_gt_info.json.
  const fs::path file = scene_ / kSceneGtEllipseName;
  std::string text = ReadFileBytes(file);
  const size_t at = text.find("\"visib_fract\":");
  ASSERT_NE(at, std::string::npos);
  const size_t end = text.find_first_of(",}", at);
  text.replace(at, end - at, "\"visib_fract\":0.123");
  WriteFile(file, text);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "0[0].visib_fract")) << Dump(r);
  EXPECT_TRUE(Names(r, file, "MANIFEST.sha256")) << Dump(r);
  ExpectCliNames(file);
}

TEST_F(VerifyTiny, NumbersInMessagesTellCloseValuesApart) {
  // visib_fract must equal scene_gt_info.json's to 1e-12 relative: one off
  // by 1e-11 is reported, and the message's two numbers differ and read
  // back as the two values exactly.
  const fs::path file = scene_ / kSceneGtEllipseName;
  Json j = Json::parse(ReadFileBytes(file));
  const double truth =
      Json::parse(ReadFileBytes(scene_ / kSceneGtInfoName))["0"][0]["visib_fract"].get<double>();
  ASSERT_GT(truth, 0.1);
  const double off = truth * (1 + 1e-11);
  j["0"][0]["visib_fract"] = off;
  WriteFile(file, j.dump());
  const VerifyReport r = VerifyDataset(data_);
  auto p = std::find_if(r.problems.begin(), r.problems.end(),
                        [](const VerifyProblem& x) { return x.field == "0[0].visib_fract"; });
  ASSERT_NE(p, r.problems.end()) << Dump(r);
  // "expected E (scene_gt_info.json), found F"
  const std::string& m = p->message;
  const size_t e = m.find("expected "), paren = m.find(" ("), f = m.find("found ");
  ASSERT_TRUE(e != std::string::npos && paren != std::string::npos && f != std::string::npos) << m;
  const std::string expected = m.substr(e + 9, paren - e - 9), found = m.substr(f + 6);
  EXPECT_NE(expected, found) << m;
  EXPECT_EQ(std::stod(expected), truth) << m;
  EXPECT_EQ(std::stod(found), off) << m;
}

TEST_F(VerifyTiny, JsonTypeChangedIsReported) {
  const fs::path file = scene_ / kSceneGtName;
  std::string text = ReadFileBytes(file);
  const size_t at = text.find("\"obj_id\":");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 9, "\"obj_id\":\"1\",\"x\":");
  WriteFile(file, text);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "obj_id")) << Dump(r);
  // The masks are still checked against scene_gt_info.json.
  EXPECT_EQ(r.masks, VerifyDataset(Pristine()).masks);
}

TEST_F(VerifyTiny, CocoExportIsChecked) {
  // The first annotation's area and the last one dropped.
  const fs::path file = CocoInstancesPath(data_, "test");
  Json j = LoadJsonFile(file);
  ASSERT_GT(j["annotations"].size(), 2u);
  j["annotations"][0]["area"] = j["annotations"][0]["area"].get<int>() + 1;
  j["annotations"].erase(j["annotations"].size() - 1);
  WriteFile(file, j.dump());
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "annotations[0].area")) << Dump(r);
  EXPECT_TRUE(Names(r, file, "found none")) << Dump(r);
}

// COCO ignore (visib_fract < 0.1), iscrowd 0 and the amodal box inside the
// image around the visible box, as bop_toolkit's calc_gt_coco.py writes them.
TEST_F(VerifyTiny, CocoIgnoreAndAmodalBoxAreChecked) {
  const fs::path file = CocoInstancesPath(data_, "test");
  Json j = LoadJsonFile(file);
  ASSERT_GT(j["annotations"].size(), 2u);
  Json& a = j["annotations"][0];
  a["ignore"] = 1 - a["ignore"].get<int>();
  Json& b = j["annotations"][1];
  b["bbox_obj"][2] = b["bbox_obj"][2].get<int>() + 200;  // past the 160-pixel image
  j["annotations"][2]["iscrowd"] = 1;
  WriteFile(file, j.dump());
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "annotations[0].ignore")) << Dump(r);
  EXPECT_TRUE(Names(r, file, "annotations[1].bbox_obj")) << Dump(r);
  EXPECT_TRUE(Names(r, file, "annotations[2].iscrowd")) << Dump(r);
}

TEST_F(VerifyTiny, UnknownMemberIsReported) {
  const fs::path file = data_ / kDatasetJsonName;
  std::string text = ReadFileBytes(file);
  text.insert(text.find('{') + 1, "\"colour\": 1,");
  WriteFile(file, text);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "colour")) << Dump(r);
}

TEST_F(VerifyTiny, DeletedFileIsReported) {
  const fs::path rgb = RgbPath(scene_, 5);
  fs::remove(rgb);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, rgb, "MANIFEST.sha256")) << Dump(r);
  ExpectCliNames(rgb);
}

TEST_F(VerifyTiny, StrayFileIsReported) {
  const fs::path stray = scene_ / "mask" / "000000_000099.png";
  fs::copy_file(MaskPath(scene_, 0, 0), stray);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, stray, "not listed")) << Dump(r);
  EXPECT_TRUE(Names(r, stray, "unexpected file")) << Dump(r);
  ExpectCliNames(stray);
}

TEST_F(VerifyTiny, UnsortedManifestIsReported) {
  const fs::path file = data_ / kManifestName;
  std::string text = ReadFileBytes(file);
  const size_t first = text.find('\n') + 1;
  const size_t second = text.find('\n', first) + 1;
  text = text.substr(first, second - first) + text.substr(0, first) + text.substr(second);
  WriteFile(file, text);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "sorted")) << Dump(r);
  EXPECT_EQ(r.problems.size(), 1u) << Dump(r);
}

TEST_F(VerifyTiny, MissingManifestIsReported) {
  fs::remove(data_ / kManifestName);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, data_ / kManifestName)) << Dump(r);
}

TEST_F(VerifyTiny, LongListsAreCapped) {
  for (const auto& e : fs::directory_iterator(scene_ / "mask_visib")) fs::remove(e.path());
  const VerifyReport r = VerifyDataset(data_);
  ASSERT_GT(r.problems.size(), 40u);
  const std::string s = r.Summary(20);
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 22) << s;
  EXPECT_NE(s.find("... and " + std::to_string(r.problems.size() - 20) + " more"),
            std::string::npos)
      << s;
  const test::RunResult v = RunVerify(data_);
  EXPECT_EQ(v.status, 2);
  EXPECT_LE(std::count(v.err.begin(), v.err.end(), '\n'), 23) << v.err;
}

TEST_F(VerifyTiny, CameraJsonChangedIsReported) {
  // A focal length that is not the images' (manifest rewritten: the check of
  // the values must find it on its own).
  const fs::path file = data_ / "camera.json";
  Json j = LoadJsonFile(file);
  j["fx"] = j["fx"].get<double>() + 1;
  WriteFile(file, j.dump());
  WriteManifest(data_);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "fx")) << Dump(r);
  EXPECT_EQ(r.problems.size(), 1u) << Dump(r);
  ExpectCliNames(file);
}

TEST_F(VerifyTiny, CameraJsonTypesAreChecked) {
  const fs::path file = data_ / "camera.json";
  Json j = LoadJsonFile(file);
  j["width"] = 160.5;
  WriteFile(file, j.dump());
  VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "width")) << Dump(r);
  ExpectCliNames(file);
  j = LoadJsonFile(Pristine() / "camera.json");
  j["height"] = 121;  // an integer, but not dataset.json's
  j["fov"] = 60;      // not a camera.json member
  WriteFile(file, j.dump());
  r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "height")) << Dump(r);
  EXPECT_TRUE(Names(r, file, "fov")) << Dump(r);
  fs::remove(file);
  r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "no such file")) << Dump(r);
}

TEST_F(VerifyTiny, ModelsEvalChangedIsReported) {
  const fs::path file = data_ / "models_eval" / "obj_000001.ply";
  std::string bytes = ReadFileBytes(file);
  bytes[bytes.size() - 3] ^= 0x21;
  WriteFile(file, bytes);
  const fs::path gone = data_ / "models_eval" / "obj_000002.ply";
  fs::remove(gone);
  WriteManifest(data_);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "models/obj_000001.ply")) << Dump(r);
  EXPECT_TRUE(Names(r, gone, "no such file")) << Dump(r);
  EXPECT_EQ(r.problems.size(), 2u) << Dump(r);
  ExpectCliNames(file);
}

TEST_F(VerifyTiny, ModelsEvalSymlinkIsReported) {
  // The same bytes through a symbolic link: not what a zip or a copy keeps.
  const fs::path file = data_ / "models_eval" / "obj_000001.ply";
  fs::remove(file);
  fs::create_symlink(fs::path("..") / "models" / "obj_000001.ply", file);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "symbolic link")) << Dump(r);
  ExpectCliNames(file);
}

TEST_F(VerifyTiny, TestTargetsChangedAreReported) {
  const fs::path file = data_ / "test_targets_bop19.json";
  Json j = LoadJsonFile(file);
  ASSERT_GT(j.size(), 2u);
  j[0]["inst_count"] = j[0]["inst_count"].get<int>() + 1;
  j.erase(j.size() - 1);
  WriteFile(file, j.dump());
  WriteManifest(data_);
  VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "[0].inst_count")) << Dump(r);
  EXPECT_TRUE(Names(r, file, "found none")) << Dump(r);
  EXPECT_EQ(r.problems.size(), 2u) << Dump(r);
  ExpectCliNames(file);
  // An entry for an object the image does not show enough of.
  j = LoadJsonFile(Pristine() / "test_targets_bop19.json");
  j.push_back({{"im_id", 0}, {"inst_count", 1}, {"obj_id", 99}, {"scene_id", 0}});
  WriteFile(file, j.dump());
  r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "obj_id 99")) << Dump(r);
  fs::remove(file);
  r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "no such file")) << Dump(r);
}

// bop_toolkit's order: an image's objects in the order of their first GT
// visible enough in scene_gt.json (tiny's image 0: obj_ids 1, 6, 10).
TEST_F(VerifyTiny, TestTargetsOutOfBopToolkitsOrderAreReported) {
  const fs::path file = data_ / "test_targets_bop19.json";
  Json j = LoadJsonFile(file);
  ASSERT_GT(j.size(), 2u);
  ASSERT_EQ(j[0]["im_id"], j[1]["im_id"]);
  std::swap(j[0], j[1]);
  WriteFile(file, j.dump());
  WriteManifest(data_);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, file, "order of their first GT")) << Dump(r);
  EXPECT_EQ(r.problems.size(), 1u) << Dump(r);
}

// A dataset written before the three BOP files existed: each is named as
// missing, with the advice to regenerate, and nothing else is reported.
TEST_F(VerifyTiny, DatasetWithoutTheBopFilesIsToldToRegenerate) {
  fs::remove(data_ / "camera.json");
  fs::remove_all(data_ / "models_eval");
  fs::remove(data_ / "test_targets_bop19.json");
  WriteManifest(data_);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_EQ(r.problems.size(), 3u) << Dump(r);
  for (const char* name : {"camera.json", "models_eval", "test_targets_bop19.json"})
    EXPECT_TRUE(Names(r, data_ / name, "regenerate")) << name << "\n" << Dump(r);
}

TEST_F(VerifyTiny, ModelsWithoutCategoriesAreToldToRegenerate) {
  // A dataset from before categories: no "category" in models_info.json
  // (models_eval/ has the same bytes, as generate writes it).
  for (const fs::path& file : {ModelsInfoPath(data_), data_ / "models_eval" / kModelsInfoName}) {
    const Json j = LoadJsonFile(file);
    std::vector<std::pair<std::string, Json>> members;
    for (size_t id = 1; j.contains(std::to_string(id)); ++id) {
      Json m = j.at(std::to_string(id));
      m.erase("category");
      members.emplace_back(std::to_string(id), m);
    }
    ASSERT_EQ(members.size(), j.size());
    fs::remove(file);
    WriteFile(file, DumpMemberLines(members));
  }
  WriteManifest(data_);
  const VerifyReport r = VerifyDataset(data_);
  EXPECT_TRUE(Names(r, ModelsInfoPath(data_), "1.category")) << Dump(r);
  EXPECT_TRUE(Names(r, ModelsInfoPath(data_), "regenerate")) << Dump(r);
  ExpectCliNames(ModelsInfoPath(data_));
}

TEST_F(VerifyTiny, CocoCategoriesAgreeWithTheModels) {
  const fs::path file = CocoInstancesPath(data_, "test");
  Json j = LoadJsonFile(file);
  ASSERT_GE(j["categories"].size(), 2u);
  j["categories"][1]["supercategory"] = "object";
  j["categories"].erase(0);
  WriteFile(file, j.dump());
  const VerifyReport r = VerifyDataset(data_);
  // After the erase, entry 0 is obj_id 2's.
  EXPECT_TRUE(Names(r, file, "categories[0].supercategory")) << Dump(r);
  EXPECT_TRUE(Names(r, file, "category with id 1")) << Dump(r);
}

TEST_F(VerifyTiny, NotAFolderIsBadInput) {
  const test::RunResult v = RunVerify(data_ / "nope");
  EXPECT_EQ(v.status, 2);
  EXPECT_NE(v.err.find("nope"), std::string::npos) << v.err;
}

}  // namespace
}  // namespace occ
