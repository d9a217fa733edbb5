// camera.json and test_targets_bop19.json against the layout bop_toolkit's
// save_json writes and the rule of its get_im_targets (a GT counts when its
// visib_fract >= 0.1), and LinkOrCopyFile.
#include "dataset/bop_dataset.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "dataset/atomic_io.h"
#include "tests/common/temp_folder.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

// The field named by the BadInput that decoding `text` throws ("" if none).
std::string BadField(const std::string& text) {
  try {
    DecodeCameraInfo(text, "camera.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), "camera.json");
    return e.field();
  }
  return "";
}

TEST(DatasetCameraJson, BopLayoutKeysSortedIntegerSize) {
  CameraInfo c;
  c.fx = 500;
  c.fy = 501.5;
  c.cx = 319.5;
  c.cy = 239.5;
  c.width = 640;
  c.height = 480;
  c.depth_scale = 0.1;
  // One member per line in sorted key order; focal lengths and the principal
  // point are floats (500.0, as Python's json writes a float), the size is
  // integers.
  EXPECT_EQ(EncodeCameraInfo(c),
            "{\n  \"cx\": 319.5,\n  \"cy\": 239.5,\n  \"depth_scale\": 0.1,\n"
            "  \"fx\": 500.0,\n  \"fy\": 501.5,\n  \"height\": 480,\n"
            "  \"width\": 640\n}\n");
  const CameraInfo back = DecodeCameraInfo(EncodeCameraInfo(c), "camera.json");
  EXPECT_EQ(back.fx, 500);
  EXPECT_EQ(back.fy, 501.5);
  EXPECT_EQ(back.cx, 319.5);
  EXPECT_EQ(back.cy, 239.5);
  EXPECT_EQ(back.width, 640);
  EXPECT_EQ(back.height, 480);
  EXPECT_EQ(back.depth_scale, 0.1);
  Eigen::Matrix3d K;
  K << 500, 0, 319.5, 0, 501.5, 239.5, 0, 0, 1;
  EXPECT_EQ(CameraInfoK(back), K);
  const CameraInfo fromK = CameraInfoFromK(K, 640, 480, 0.1);
  EXPECT_EQ(EncodeCameraInfo(fromK), EncodeCameraInfo(c));
}

TEST(DatasetCameraJson, BadFieldsAreNamed) {
  const std::string ok =
      R"({"cx": 1, "cy": 2, "depth_scale": 1.0, "fx": 3, "fy": 4, "height": 5, "width": 6})";
  EXPECT_EQ(BadField(ok), "");
  auto with = [&](const std::string& key, const std::string& value) {
    std::string t = ok;
    const size_t at = t.find("\"" + key + "\": ") + key.size() + 4;
    t.replace(at, t.find_first_of(",}", at) - at, value);
    return t;
  };
  EXPECT_EQ(BadField(with("width", "6.5")), "width");
  EXPECT_EQ(BadField(with("height", "0")), "height");
  EXPECT_EQ(BadField(with("fx", "\"3\"")), "fx");
  EXPECT_EQ(BadField(with("fy", "-4")), "fy");
  EXPECT_EQ(BadField(with("cx", "null")), "cx");
  EXPECT_EQ(BadField(with("depth_scale", "0")), "depth_scale");
  EXPECT_EQ(BadField(R"({"cx": 1, "cy": 2, "fx": 3, "fy": 4, "height": 5, "width": 6})"),
            "depth_scale");
}

GtInfo Visible(double visib_fract) {
  GtInfo g;
  g.visib_fract = visib_fract;
  return g;
}

TEST(DatasetTestTargets, CountsGtsAtLeastTenPercentVisiblePerObject) {
  SceneGt gt;
  SceneGtInfo info;
  // Image 0: obj 1 twice (0.1 exactly counts, as bop_toolkit keeps
  // visib_fract >= visib_gt_min), obj 2 just under, obj 3 whole.
  gt[0] = {{1}, {2}, {1}, {3}};
  info[0] = {Visible(0.1), Visible(0.0999), Visible(0.5), Visible(1.0)};
  // Image 1: nothing visible enough, no entry. Image 2: obj 2 once.
  gt[1] = {{2}, {1}};
  info[1] = {Visible(0.05), Visible(0)};
  gt[2] = {{2}, {2}};
  info[2] = {Visible(0.3), Visible(0.01)};
  // Image 3: objects in bop_toolkit's order (enumerate_test_targets.py, a
  // dict in insertion order): 5 first (its first GT comes first), then 2;
  // obj 4's first GT is not visible enough, its second is, so 4 comes last.
  gt[3] = {{4}, {5}, {2}, {5}, {4}};
  info[3] = {Visible(0.05), Visible(0.9), Visible(0.4), Visible(0.2), Visible(0.6)};
  const std::vector<TestTarget> t = SceneTestTargets(7, gt, info);
  const std::vector<TestTarget> want = {{7, 0, 1, 2}, {7, 0, 3, 1}, {7, 2, 2, 1},
                                        {7, 3, 5, 2}, {7, 3, 2, 1}, {7, 3, 4, 1}};
  EXPECT_EQ(t, want);

  // Disagreeing files are refused.
  info[2].pop_back();
  EXPECT_THROW(SceneTestTargets(7, gt, info), Error);
}

// By scene and image; an image's objects keep the order given (bop_toolkit's,
// from SceneTestTargets), not sorted by obj_id.
TEST(DatasetTestTargets, SortedByImageOneElementPerLine) {
  const std::string text =
      EncodeTestTargets({{1, 0, 2, 1}, {0, 3, 4, 1}, {0, 3, 1, 2}, {0, 10, 1, 1}, {0, 2, 5, 3}});
  EXPECT_EQ(text,
            "[\n"
            "  {\"im_id\":2,\"inst_count\":3,\"obj_id\":5,\"scene_id\":0},\n"
            "  {\"im_id\":3,\"inst_count\":1,\"obj_id\":4,\"scene_id\":0},\n"
            "  {\"im_id\":3,\"inst_count\":2,\"obj_id\":1,\"scene_id\":0},\n"
            "  {\"im_id\":10,\"inst_count\":1,\"obj_id\":1,\"scene_id\":0},\n"
            "  {\"im_id\":0,\"inst_count\":1,\"obj_id\":2,\"scene_id\":1}\n"
            "]\n");
  const std::vector<TestTarget> back = DecodeTestTargets(text, "t.json");
  ASSERT_EQ(back.size(), 5u);
  EXPECT_EQ(back[2], (TestTarget{0, 3, 1, 2}));
  EXPECT_EQ(EncodeTestTargets({}), "[\n]\n");
  EXPECT_THROW(EncodeTestTargets({{0, 1, 1, 1}, {0, 1, 1, 2}}), Error);
  EXPECT_THROW(EncodeTestTargets({{0, 1, 1, 1}, {0, 1, 2, 1}, {0, 1, 1, 2}}), Error);
  EXPECT_THROW(EncodeTestTargets({{0, 1, 1, 0}}), Error);
  try {
    DecodeTestTargets(R"([{"im_id": 0, "inst_count": 0, "obj_id": 1, "scene_id": 0}])", "t.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "[0].inst_count");
  }
}

TEST(DatasetLinkOrCopyFile, RegularFileWithTheSameBytes) {
  test::TempFolder dir;
  const fs::path from = dir.path() / "a.ply", to = dir.path() / "b.ply";
  WriteFile(from, std::string("ply\0binary", 10));
  LinkOrCopyFile(from, to);
  EXPECT_FALSE(fs::is_symlink(to));
  EXPECT_TRUE(fs::is_regular_file(to));
  EXPECT_EQ(ReadFileBytes(to), ReadFileBytes(from));
  // An existing target is not replaced.
  EXPECT_THROW(LinkOrCopyFile(from, to), Error);
  EXPECT_THROW(LinkOrCopyFile(dir.path() / "none", dir.path() / "c"), Error);
}

TEST(DatasetLinkOrCopyFile, CopiesAcrossFileSystems) {
  // /dev/shm is usually another file system than the temp folder, where no
  // hard link can be made.
  test::TempFolder dir;
  struct stat a, b;
  if (::stat(dir.path().c_str(), &a) != 0 || ::stat("/dev/shm", &b) != 0 || a.st_dev == b.st_dev ||
      ::access("/dev/shm", W_OK) != 0) {
    GTEST_SKIP() << "no second writable file system at /dev/shm";
  }
  const fs::path from = fs::path("/dev/shm") / ("occ_link_test_" + std::to_string(::getpid()));
  WriteFile(from, "bytes");
  const fs::path to = dir.path() / "copy";
  LinkOrCopyFile(from, to);
  EXPECT_EQ(ReadFileBytes(to), "bytes");
  fs::remove(from);
  EXPECT_EQ(ReadFileBytes(to), "bytes");
}

}  // namespace
}  // namespace occ
