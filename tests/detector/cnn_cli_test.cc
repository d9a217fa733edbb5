// ellipse-cnn through the occbench executable: a fresh model trained for a
// few hundred iterations fits its small training set; a killed and resumed
// training ends with the same model as one that ran through; detection reads
// the RGB images alone (a copy of the dataset without masks, depth and GT
// files gives the same bytes), is reproducible, and refuses bad input with
// exit 2 naming the file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <thread>

#include "bench/calibration.h"
#include "bench/score2d.h"
#include "dataset/detections_file.h"
#include "dataset/estimates_file.h"
#include "dataset/models.h"
#include "tests/common/cli.h"
#include "tests/common/temp_folder.h"
#include "tests/common/tiny_dataset.h"

namespace occ::test {
namespace {

namespace fs = std::filesystem;

// The bundled model's AP at ellipse IoU 0.5 on the held-out sets below
// (measured, BENCHMARKS.md) minus 10 points.
constexpr double kCupsFloor = 87;   // measured 97.0 (the 30000-iteration model, flip test)
constexpr double kFruitFloor = 87;  // measured 97.4

// A small network: the tiny preset's 160x120 images at scale 1.
const char kSmall[] = " --input-long 160 --crop 128 --width 16 --head 32 --batch 8 --threads 1";
// The fitting test's network: wider, since tiny's 32 GTs include four teapot
// slivers (visibility 0.04 to 0.27, 40 to 70 pixels) whose whole ellipse it
// must learn. Measured on tiny (val AP50 of the last epochs): width 16 head 32
// plateaus at 84-91 (800 and 1600 iterations, seeds 1 and 2; seed 1 ended at
// 69.6 after 800); width 24 head 48 ends at 95.3 and 96.7 after 800
// (seeds 1, 2) and at 99.9 after 1200. 800 iterations: under the sanitizer
// build (2x) on a loaded machine 1000 ran past the CLI runner's 600 s.
const char kFitNet[] = " --input-long 160 --crop 128 --width 24 --head 48 --batch 8 --threads 1";

// The shared tiny dataset (tests/common/tiny_dataset.h); models and
// outputs in a folder of the suite's own.
class CnnCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { root_ = new TempFolder("occ_cnn_test"); }
  // The fitting test's training run (ctest runs each test in a process of
  // its own, so only the test that needs it pays for it).
  static const RunResult& Fit() {
    if (!fit_) {
      fit_ = new RunResult(Occbench("train-detector --method ellipse-cnn --data " + Quote(Data()) +
                                    " --val " + Quote(Data()) + " --out " + Quote(Model()) +
                                    " --iterations 800" + kFitNet));
    }
    return *fit_;
  }
  static void TearDownTestSuite() {
    delete root_;
    delete fit_;
    fit_ = nullptr;
  }
  static std::string Data() { return TinyDataset().string(); }
  static std::string Model() { return (root_->path() / "fit.pt").string(); }
  static std::string Path(const std::string& name) { return (root_->path() / name).string(); }
  static TempFolder* root_;
  static RunResult* fit_;
};
TempFolder* CnnCli::root_ = nullptr;
RunResult* CnnCli::fit_ = nullptr;

TEST_F(CnnCli, AFreshModelFitsItsSmallTrainingSet) {
  ASSERT_EQ(Fit().status, 0) << fit_->out;
  // The last epoch's validation on the training set itself (bench's AP at
  // ellipse IoU 0.5, every category of tiny: duck, cup, fruit, teapot).
  const std::regex line("val AP50 ([0-9.]+)");
  double last = -1;
  for (std::sregex_iterator it(fit_->out.begin(), fit_->out.end(), line), end; it != end; ++it)
    last = std::stod((*it)[1]);
  EXPECT_GE(last, 90.0) << fit_->out;
  // One line per epoch (not a terminal: no progress bar).
  EXPECT_NE(fit_->out.find("epoch 32/32 it 800/800"), std::string::npos) << fit_->out;
  EXPECT_EQ(fit_->out.find('\r'), std::string::npos);
  ASSERT_TRUE(fs::exists(Model()));
  EXPECT_TRUE(fs::exists(Model() + ".checkpoint"));
}

TEST_F(CnnCli, AKilledAndResumedTrainingEndsWithTheSameModel) {
  // The same command in two folders (a relative --out, so that the recorded
  // command is the same too): one runs through, one is killed after its
  // first checkpoint and resumed. The checkpoint must carry the weights'
  // moving average (the model written) as well as the weights; offsets on
  // the predicted box make the targets depend on the weights too.
  const std::string train = "train-detector --method ellipse-cnn --data " + Quote(Data()) +
                            " --out model.pt --iterations 75 --offset-box predicted" +
                            std::string(kSmall);
  fs::create_directories(Path("through"));
  fs::create_directories(Path("killed"));
  const RunResult a =
      Shell("cd " + Quote(Path("through")) + " && " + Quote(OCC_BINARY) + " " + train);
  ASSERT_EQ(a.status, 0) << a.out;

  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (chdir(Path("killed").c_str()) != 0) _exit(3);
    execl("/bin/sh", "sh", "-c",
          ("exec " + Quote(OCC_BINARY) + " " + train + " > log 2>&1").c_str(),
          static_cast<char*>(nullptr));
    _exit(3);
  }
  const fs::path ckpt = Path("killed") + "/model.pt.checkpoint";
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(ckpt) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(300)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(fs::exists(ckpt));
  ASSERT_TRUE(WIFSIGNALED(st)) << "finished before it was killed";
  EXPECT_FALSE(fs::exists(Path("killed") + "/model.pt"));
  const RunResult b = Shell("cd " + Quote(Path("killed")) + " && " + Quote(OCC_BINARY) + " " +
                            train + " --resume model.pt.checkpoint");
  ASSERT_EQ(b.status, 0) << b.out;
  EXPECT_NE(b.out.find("(from 25)"), std::string::npos) << b.out;
  EXPECT_EQ(ReadText(Path("through") + "/model.pt"), ReadText(Path("killed") + "/model.pt"));

  // A checkpoint of other options is refused, naming the option.
  const std::vector<std::pair<std::string, std::string>> others = {
      {" --iterations 80 --offset-box predicted", "options.iterations"},
      {" --iterations 75 --ema 0.99 --offset-box predicted", "options.ema"},
      {" --iterations 75 --offset-box gt", "options.offset_box"}};
  for (const auto& [flags, field] : others) {
    const RunResult d =
        Shell("cd " + Quote(Path("killed")) + " && " + Quote(OCC_BINARY) +
              " train-detector --method ellipse-cnn --data " + Quote(Data()) + " --out other.pt" +
              std::string(kSmall) + flags + " --resume model.pt.checkpoint");
    EXPECT_EQ(d.status, 2) << flags << "\n" << d.out;
    EXPECT_NE(d.out.find("model.pt.checkpoint"), std::string::npos) << d.out;
    EXPECT_NE(d.out.find(field), std::string::npos) << d.out;
  }
}

TEST_F(CnnCli, DetectionReadsTheRgbImagesAloneAndIsReproducible) {
  // The bundled model (compiled in: no --model).
  const std::string det = " --method ellipse-cnn --threads 2";
  const RunResult a =
      Occbench("detect --data " + Quote(Data()) + det + " --out " + Quote(Path("a.json")));
  ASSERT_EQ(a.status, 0) << a.out;
  // A copy without masks, depth and every GT file.
  const fs::path copy = Path("rgb-only");
  fs::copy(Data(), copy, fs::copy_options::recursive);
  for (const auto& scene : fs::directory_iterator(copy / "test")) {
    for (const char* sub : {"mask", "mask_visib", "depth"}) fs::remove_all(scene.path() / sub);
    for (const char* f : {"scene_gt.json", "scene_gt_info.json", "scene_gt_ellipse.json",
                          "scene_gt_ellipsoid.json"})
      fs::remove(scene.path() / f);
  }
  fs::remove_all(copy / "coco");
  const RunResult b =
      Occbench("detect --data " + Quote(copy.string()) + det + " --out " + Quote(Path("b.json")));
  ASSERT_EQ(b.status, 0) << b.out;
  const std::string bytes = ReadText(Path("a.json"));
  EXPECT_EQ(bytes, ReadText(Path("b.json")));
  EXPECT_NE(bytes.find("\"category\""), std::string::npos);
  EXPECT_NE(bytes.find("\"sigma_obs\""), std::string::npos);
  EXPECT_EQ(bytes.find("\"inst_id\""), std::string::npos);
  // Same input, same bytes, whatever the thread count (images run in
  // parallel, each on one thread).
  const RunResult c = Occbench("detect --data " + Quote(Data()) +
                               " --method ellipse-cnn --threads 1 --out " + Quote(Path("c.json")));
  ASSERT_EQ(c.status, 0) << c.out;
  EXPECT_EQ(bytes, ReadText(Path("c.json")));
  // Scored by category, with sigmas (calibration).
  const RunResult s = Occbench("score --data " + Quote(Data()) + " --detections " +
                               Quote(Path("a.json")) + " --out " + Quote(Path("s.json")));
  EXPECT_EQ(s.status, 0) << s.out;
  // The flip test is on by default and recorded; --no-flip-test makes one
  // pass per image, and other detections; only ellipse-cnn takes it.
  const Json pa = Json::parse(bytes).at("params");
  EXPECT_EQ(pa.at("flip_test"), true);
  const RunResult n = Occbench("detect --data " + Quote(Data()) + det + " --no-flip-test --out " +
                               Quote(Path("n.json")));
  ASSERT_EQ(n.status, 0) << n.out;
  const Json one = Json::parse(ReadText(Path("n.json")));
  EXPECT_EQ(one.at("params").at("flip_test"), false);
  EXPECT_NE(one.at("detections"), Json::parse(bytes).at("detections"));
  const RunResult m = Occbench("detect --data " + Quote(Data()) +
                               " --method maskfit --no-flip-test --out " + Quote(Path("m.json")));
  EXPECT_EQ(m.status, 2) << m.out;
  EXPECT_NE(m.out.find("--no-flip-test"), std::string::npos) << m.out;
}

TEST_F(CnnCli, BadModelsAndDatasetsExitTwoNamingTheFile) {
  const std::string out = " --out " + Quote(Path("x.json"));
  const RunResult missing =
      Occbench("detect --data " + Quote(Data()) + " --method ellipse-cnn --model " +
               Quote(Path("none.pt")) + out);
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_NE(missing.out.find("none.pt"), std::string::npos) << missing.out;

  {
    std::ofstream f(Path("corrupt.pt"), std::ios::binary);
    f << "PK\x03\x04 this is not a model";
  }
  const RunResult corrupt =
      Occbench("detect --data " + Quote(Data()) + " --method ellipse-cnn --model " +
               Quote(Path("corrupt.pt")) + out);
  EXPECT_EQ(corrupt.status, 2) << corrupt.out;
  EXPECT_NE(corrupt.out.find("corrupt.pt"), std::string::npos) << corrupt.out;

  // An ellipse-unc model (JSON) given to ellipse-cnn.
  const RunResult unc = Occbench(
      "detect --data " + Quote(Data()) + " --method ellipse-cnn --model " +
      Quote(std::string(OCC_SOURCE_DIR) + "/detector/models/ellipse_unc_default.json") + out);
  EXPECT_EQ(unc.status, 2) << unc.out;
  EXPECT_NE(unc.out.find("ellipse_unc_default.json"), std::string::npos) << unc.out;

  // A dataset without rgb/ (the bundled model).
  const fs::path copy = Path("no-rgb");
  fs::copy(Data(), copy, fs::copy_options::recursive);
  fs::remove_all(copy / "test" / "000000" / "rgb");
  const RunResult norgb =
      Occbench("detect --data " + Quote(copy.string()) + " --method ellipse-cnn" + out);
  EXPECT_EQ(norgb.status, 2) << norgb.out;
  EXPECT_NE(norgb.out.find("rgb/000000.png"), std::string::npos) << norgb.out;
  EXPECT_FALSE(fs::exists(Path("x.json")));
}

TEST_F(CnnCli, RecalibrationScalesSigmasPerCategoryToCoverItsValidationSet) {
  // calibrate-detector on tiny (a validation set here) at coverage 0.68.
  const std::string cal = Path("cal.pt");
  const RunResult c = Occbench("calibrate-detector --method ellipse-cnn --data " + Quote(Data()) +
                               " --coverage 0.68 --threads 2 --out " + Quote(cal));
  ASSERT_EQ(c.status, 0) << c.out;
  // The bundled model is recalibrated: --uncalibrated gives the network's own
  // sigmas, which cal.pt's factors (fitted on tiny) scale.
  const RunResult raw = Occbench("detect --method ellipse-cnn --uncalibrated --threads 2 --data " +
                                 Quote(Data()) + " --out " + Quote(Path("raw.json")));
  ASSERT_EQ(raw.status, 0) << raw.out;
  const RunResult rec = Occbench("detect --method ellipse-cnn --threads 2 --data " + Quote(Data()) +
                                 " --model " + Quote(cal) + " --out " + Quote(Path("rec.json")));
  ASSERT_EQ(rec.status, 0) << rec.out;
  const DetectionsFile a = ReadDetections(Path("raw.json"));
  const DetectionsFile b = ReadDetections(Path("rec.json"));
  EXPECT_FALSE(a.params["sigma_recalibrated"].get<bool>());
  EXPECT_TRUE(b.params["sigma_recalibrated"].get<bool>());
  // Fitted, as detected, with the flip test; the file says so.
  EXPECT_TRUE(b.params["flip_test"].get<bool>());
  EXPECT_TRUE(b.params["calibration_flip_test"].get<bool>());
  EXPECT_FALSE(a.params.contains("calibration_flip_test"));
  // The same detections; each sigma times one factor per category and offset.
  ASSERT_EQ(a.detections.size(), b.detections.size());
  std::map<std::string, std::array<double, 6>> factor;
  for (size_t i = 0; i < a.detections.size(); ++i) {
    const Detection &x = a.detections[i], &y = b.detections[i];
    ASSERT_EQ(x.category, y.category);
    EXPECT_EQ(x.score, y.score);
    EXPECT_EQ(x.ellipse->cx, y.ellipse->cx);
    EXPECT_EQ(*x.offsets, *y.offsets);
    EXPECT_EQ(x.sigma_obs, y.sigma_obs);
    auto [it, first] = factor.emplace(x.category, std::array<double, 6>{});
    for (int j = 0; j < 6; ++j) {
      const double r = (*y.sigma)[j] / (*x.sigma)[j];
      if (first) it->second[j] = r;
      EXPECT_NEAR(r, it->second[j], 1e-6 * r) << x.category << " offset " << j;
    }
  }
  // Every category the fit matched is printed with its factors.
  for (const auto& [category, f] : factor) {
    const bool printed = c.out.find("  " + category) != std::string::npos;
    if (!printed) {
      for (double r : f) EXPECT_NEAR(r, 1, 1e-6) << category;
    }
  }
  // On the set it was fitted on, at least 0.68 of the matched detections of
  // each category lie within one sigma, per offset, so the pooled share as
  // score computes it is at least 0.68 too (and not far above: 8 matches a
  // category).
  const ModelCategories cats = ReadModelCategories(Data());
  std::vector<GtItem> gts = CollectGt2d(ReadAllScenes(Data()));
  std::vector<Detection> dets = b.detections;
  ToCategoryClasses(cats, &gts, &dets);
  const Calibration k = CalibrateDetections(gts, dets);
  ASSERT_GT(k.with_sigma, 0);
  for (int j = 0; j < 6; ++j) {
    EXPECT_GE(k.within_one_sigma[j], 0.68) << "offset " << j;
    EXPECT_LE(k.within_one_sigma[j], 0.85) << "offset " << j;
  }
  // Recalibrating the recalibrated model fits on the network's own sigmas
  // again: the same factors.
  const RunResult again =
      Occbench("calibrate-detector --method ellipse-cnn --data " + Quote(Data()) + " --model " +
               Quote(cal) + " --coverage 0.68 --threads 1 --out " + Quote(Path("cal2.pt")));
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_EQ(again.out.substr(again.out.find('\n')), c.out.substr(c.out.find('\n')));
  // Only ellipse-cnn's sigmas are recalibrated.
  const RunResult bad = Occbench("detect --method maskfit --uncalibrated --data " + Quote(Data()) +
                                 " --out " + Quote(Path("bad.json")));
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("--uncalibrated"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(Path("bad.json")));
  // Factors for one-pass detection: calibrate-detector --no-flip-test.
  const std::string cal1 = Path("cal1.pt");
  const RunResult c1 =
      Occbench("calibrate-detector --method ellipse-cnn --no-flip-test --data " + Quote(Data()) +
               " --coverage 0.68 --threads 2 --out " + Quote(cal1));
  ASSERT_EQ(c1.status, 0) << c1.out;
  const RunResult one =
      Occbench("detect --method ellipse-cnn --no-flip-test --threads 2 --data " + Quote(Data()) +
               " --model " + Quote(cal1) + " --out " + Quote(Path("one.json")));
  ASSERT_EQ(one.status, 0) << one.out;
  const DetectionsFile o1 = ReadDetections(Path("one.json"));
  EXPECT_FALSE(o1.params["flip_test"].get<bool>());
  EXPECT_FALSE(o1.params["calibration_flip_test"].get<bool>());

  // Bad input: exit 2 naming the option, nothing written.
  const RunResult method = Occbench("calibrate-detector --method ellipse-unc --data " +
                                    Quote(Data()) + " --out " + Quote(Path("bad.pt")));
  EXPECT_EQ(method.status, 2) << method.out;
  EXPECT_NE(method.out.find("--method"), std::string::npos) << method.out;
  const RunResult coverage =
      Occbench("calibrate-detector --method ellipse-cnn --data " + Quote(Data()) +
               " --coverage 1.5 --out " + Quote(Path("bad.pt")));
  EXPECT_EQ(coverage.status, 2) << coverage.out;
  EXPECT_NE(coverage.out.find("--coverage"), std::string::npos) << coverage.out;
  EXPECT_FALSE(fs::exists(Path("bad.pt")));
}

// AP at ellipse IoU 0.5 (percent) of a detections file, by category.
double Ap50(const std::string& data, const std::string& detections) {
  const DetectionsFile f = ReadDetections(detections);
  const ModelCategories cats = ReadModelCategories(data);
  Score2dOptions o;
  o.iou_thresholds = {0.5};
  return ScoreDetections(f.detections, ReadAllScenes(data), o, &cats).overall.AP_star;
}

TEST_F(CnnCli, TheBundledModelFindsHeldOutCupsAndFruit) {
  // Small held-out sets: the first scene of the cups test preset (12 of its
  // views) and two scenes of the fruit test preset, at their own seeds
  // (never trained on). The floors are the values measured for the bundled
  // model (BENCHMARKS.md, ellipse-cnn) minus a margin of 10 points.
  const std::vector<std::pair<std::string, std::string>> sets = {
      {"cups", R"({"preset": "cups", "scenes": 1, "camera": {"views": 12}})"},
      {"fruit", R"({"preset": "fruit", "scenes": 2})"}};
  const std::map<std::string, double> floor = {{"cups", kCupsFloor}, {"fruit", kFruitFloor}};
  for (const auto& [name, config] : sets) {
    {
      std::ofstream f(Path(name + ".json"));
      f << config;
    }
    const std::string data = Path("held-" + name);
    const RunResult g = Occbench("generate --config " + Quote(Path(name + ".json")) + " --out " +
                                 Quote(data) + " --threads 2");
    ASSERT_EQ(g.status, 0) << g.out;
    const std::string out = Path("held-" + name + ".json");
    const RunResult d = Occbench("detect --data " + Quote(data) +
                                 " --method ellipse-cnn --threads 2 --out " + Quote(out));
    ASSERT_EQ(d.status, 0) << d.out;
    const double ap50 = Ap50(data, out);
    std::cout << name << ": AP at ellipse IoU 0.5 " << ap50 << "\n";
    EXPECT_GE(ap50, floor.at(name)) << name;
  }
}

}  // namespace
}  // namespace occ::test
