// occbench show on a generated tiny dataset: GT ellipses are drawn green
// where the ellipse of scene_gt_ellipse.json runs, exact detections red on
// top of them, estimates equal to the GT ellipsoids projected cyan on top of
// those; the PNG has the view's size; a contact sheet has its tiles; bad
// input exits 2 and writes nothing.
#include "bench/overlay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "dataset/atomic_io.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/png_io.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "tests/common/tiny_dataset.h"
#include "util/error.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

// occbench ARGS: its exit status, its stderr into *err.
int RunOccbench(const std::string& args, std::string* err = nullptr) {
  const test::RunResult r = test::Occbench(args, test::kTimeoutS, test::Stderr::kApart);
  if (err) *err = r.err;
  return r.status;
}

using Rgb = std::array<int, 3>;
bool Green(const Rgb& c) { return c[1] >= 140 && c[1] > c[0] + 60 && c[1] > c[2] + 60; }
bool Red(const Rgb& c) { return c[0] >= 140 && c[0] > c[1] + 50 && c[0] > c[2] + 50; }
bool Cyan(const Rgb& c) { return c[2] >= 120 && c[1] >= 120 && c[0] < 110; }

Rgb At(const ImageRgb8& img, int u, int v) {
  const size_t i = 3 * (size_t(v) * img.width + u);
  return {img.data[i], img.data[i + 1], img.data[i + 2]};
}

class OverlayTiny : public ::testing::Test {
 protected:
  // The shared tiny dataset (tests/common/tiny_dataset.h) and its exact
  // detections.
  static void SetUpTestSuite() {
    dir_ = new test::TempFolder();
    const std::string d = data().string();
    ASSERT_EQ(RunOccbench("detect --data '" + d + "' --method oracle-noise --noise 0 --out '" +
                          detections().string() + "'"),
              0);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path data() { return test::TinyDataset(); }
  static fs::path detections() { return dir_->path() / "exact.json"; }

  // Over all views, the share of points along each GT ellipse (wholly inside
  // the image) with a pixel within one of them that passes `colour` (points
  // where the view has that colour already are left out).
  static double ShareOnGtBoundaries(const OverlayInputs& in, bool (*colour)(const Rgb&),
                                    bool labels = false) {
    int hits = 0, total = 0;
    for (const auto& [im, gts] : in.scene.gt_ellipse) {
      const ImageRgb8 drawn = DrawOverlay(in, im, 1, labels);
      const ImageRgb8 rgb = ReadPngRgb8(RgbPath(in.scene_dir, im));
      EXPECT_EQ(drawn.width, rgb.width);
      EXPECT_EQ(drawn.height, rgb.height);
      for (const GtEllipse& g : gts) {
        if (!g.ellipse) continue;
        const Eigen::Vector4d b = BoundingBox(*g.ellipse);
        if (b[0] < 2 || b[1] < 2 || b[0] + b[2] > rgb.width - 3 || b[1] + b[3] > rgb.height - 3)
          continue;
        for (int k = 0; k < 200; ++k) {
          const Eigen::Vector2d p = PointAt(*g.ellipse, 2 * kPi * k / 200);
          const int u0 = std::lround(p.x()), v0 = std::lround(p.y());
          // A one-pixel anti-aliased line covers the pixel it crosses most.
          bool hit = false, before = false;
          for (int v = v0 - 1; v <= v0 + 1; ++v) {
            for (int u = u0 - 1; u <= u0 + 1; ++u) {
              hit |= colour(At(drawn, u, v));
              before |= colour(At(rgb, u, v));
            }
          }
          if (before) continue;  // the view has that colour there already
          ++total;
          hits += hit;
        }
      }
    }
    EXPECT_GT(total, 1000);
    return total ? double(hits) / total : 0;
  }

  static test::TempFolder* dir_;
  test::TempFolder work_;
};
test::TempFolder* OverlayTiny::dir_ = nullptr;

TEST_F(OverlayTiny, GtEllipsesAreGreenWhereTheyRun) {
  const OverlayInputs in = LoadOverlayInputs(data(), 0);
  EXPECT_GE(ShareOnGtBoundaries(in, Green), 0.97);
  // Labels (the visibilities, green too) cover a few points.
  EXPECT_GE(ShareOnGtBoundaries(in, Green, true), 0.9);
}

TEST_F(OverlayTiny, ExactDetectionsAreRedOnTheGt) {
  const OverlayInputs in = LoadOverlayInputs(data(), 0, detections());
  EXPECT_GE(ShareOnGtBoundaries(in, Red), 0.95);
}

TEST_F(OverlayTiny, GtEllipsoidsAsEstimatesProjectOntoTheGtEllipses) {
  // An estimates file holding the GT ellipsoids: their projections must run
  // along the GT ellipses that the generator wrote.
  const OverlayInputs gt = LoadOverlayInputs(data(), 0);
  EstimatesFile f;
  f.method = "gt";
  f.dataset = DatasetHash(data());
  for (const InstanceEllipsoid& e : gt.scene.ellipsoids) {
    EstimateEntry x;
    x.scene_id = 0;
    x.inst_id = e.inst_id;
    x.obj_id = e.obj_id;
    x.ellipsoid = e.ellipsoid;
    for (const auto& [im, cam] : gt.scene.camera) x.views_used.push_back(im);
    f.estimates.push_back(x);
  }
  const fs::path path = work_.path() / "gt_estimates.json";
  WriteEstimates(path, f);
  const OverlayInputs in = LoadOverlayInputs(data(), 0, {}, path);
  EXPECT_GE(ShareOnGtBoundaries(in, Cyan), 0.95);
}

TEST_F(OverlayTiny, ShowWritesAPngOfTheViewsSize) {
  const fs::path out = work_.path() / "show.png";
  std::string err;
  ASSERT_EQ(RunOccbench("show --data '" + data().string() + "' --scene 0 --image 3 --detections '" +
                            detections().string() + "' --out '" + out.string() + "'",
                        &err),
            0)
      << err;
  const std::string bytes = ReadFileBytes(out);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const ImageRgb8 png = DecodePngRgb8(bytes, out.string());
  const ImageRgb8 rgb = ReadPngRgb8(RgbPath(data() / "test" / "000000", 3));
  EXPECT_EQ(png.width, rgb.width);
  EXPECT_EQ(png.height, rgb.height);
  EXPECT_EQ(test::Entries(work_.path()), std::vector<std::string>{"show.png"});
}

TEST_F(OverlayTiny, ContactSheetHasItsTiles) {
  const OverlayInputs in = LoadOverlayInputs(data(), 0, detections());
  const std::vector<int> ids = SelectImages(in, "", 1);
  ASSERT_EQ(ids.size(), 8u);
  EXPECT_EQ(SelectImages(in, "0-3,6", 2), (std::vector<int>{0, 2, 6}));
  GridOptions o;
  o.tile_width = 80;  // half of 160x120
  o.columns = 3;
  const ImageRgb8 sheet = DrawContactSheet(in, ids, o);
  EXPECT_EQ(sheet.width, 3 * 80 + 2 * 2);
  EXPECT_EQ(sheet.height, 3 * 60 + 2 * 2);
  // The default layout is about square.
  o.columns = 0;
  EXPECT_EQ(DrawContactSheet(in, ids, o).width, 3 * 80 + 2 * 2);
  // From the command line too.
  const fs::path out = work_.path() / "grid.png";
  ASSERT_EQ(
      RunOccbench("show --data '" + data().string() +
                  "' --scene 0 --grid --images 0-3 --tile-width 80 --out '" + out.string() + "'"),
      0);
  const ImageRgb8 png = ReadPngRgb8(out);
  EXPECT_EQ(png.width, 2 * 80 + 2);
  EXPECT_EQ(png.height, 2 * 60 + 2);
}

TEST_F(OverlayTiny, DetectionsOfAnotherDatasetAreRefused) {
  std::string text = ReadFileBytes(detections());
  const std::string hash = DatasetHash(data());
  const size_t at = text.find(hash);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, hash.size(), std::string(64, '0'));
  const fs::path other = work_.path() / "other.json";
  WriteFile(other, text);
  try {
    LoadOverlayInputs(data(), 0, other);
    ADD_FAILURE() << "accepted detections of another dataset";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), other.string());
    EXPECT_EQ(e.field(), "dataset");
  }
  const fs::path out = work_.path() / "no.png";
  std::string err;
  EXPECT_EQ(RunOccbench("show --data '" + data().string() + "' --scene 0 --image 0 --detections '" +
                            other.string() + "' --out '" + out.string() + "'",
                        &err),
            2);
  EXPECT_NE(err.find(other.string()), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(test::Entries(work_.path()), std::vector<std::string>{"other.json"});
}

TEST_F(OverlayTiny, NoSuchSceneOrImageExitsTwo) {
  const fs::path out = work_.path() / "no.png";
  const std::string d = "show --data '" + data().string() + "' --out '" + out.string() + "' ";
  std::string err;
  EXPECT_EQ(RunOccbench(d + "--scene 7 --image 0", &err), 2);
  EXPECT_NE(err.find("--scene"), std::string::npos) << err;
  EXPECT_EQ(RunOccbench(d + "--scene 0 --image 99", &err), 2);
  EXPECT_NE(err.find(kSceneCameraName), std::string::npos) << err;
  EXPECT_NE(err.find("--image"), std::string::npos) << err;
  EXPECT_EQ(RunOccbench(d + "--scene 0 --grid --images 0,x", &err), 2);
  EXPECT_EQ(RunOccbench(d + "--scene 0 --image 0 --detections '" +
                            (work_.path() / "missing.json").string() + "'",
                        &err),
            2);
  EXPECT_NE(err.find("missing.json"), std::string::npos) << err;
  EXPECT_EQ(RunOccbench("show --data '" + (work_.path() / "nodata").string() +
                            "' --scene 0 --image 0 --out '" + out.string() + "'",
                        &err),
            2);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace occ
