// ellipse-cnn's pieces against independent truth: the torch losses against
// geometry/'s double-precision eq. 3 and eq. 8 and closed forms of eq. 7
// and 9; the exact label transform against brute force over every pixel;
// model files round-tripping and refused when wrong; the flip test's
// mirror symmetry.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "detector/cnn/cnn_data.h"
#include "detector/cnn/cnn_infer.h"
#include "detector/cnn/cnn_loss.h"
#include "detector/cnn/cnn_net.h"
#include "geometry/ellipse.h"
#include "geometry/offsets.h"
#include "util/error.h"
#include "util/random.h"

namespace occ::cnn {
namespace {

Ellipse RandomEllipse(Rng& rng) {
  Ellipse e;
  e.cx = rng.Uniform(20, 200);
  e.cy = rng.Uniform(20, 150);
  e.a = rng.Uniform(5, 60);
  e.b = rng.Uniform(3, e.a);
  e.theta = rng.Uniform(-kPi / 2, kPi / 2);
  return Canonical(e);
}

Square RandomSquare(Rng& rng, const Ellipse& e) {
  Square q;
  q.x = e.cx + rng.Uniform(-10, 10);
  q.y = e.cy + rng.Uniform(-10, 10);
  q.l = rng.Uniform(0.3, 1.0) * 2 * std::sqrt(e.a * e.a + e.b * e.b);
  return q;
}

torch::Tensor ToTensor(const Offsets& d) {
  torch::Tensor t = torch::zeros({6}, torch::kDouble);
  for (int j = 0; j < 6; ++j) t[j] = d[j];
  return t;
}

TEST(CnnLoss, DivergenceEqualsTheDoublePrecisionEq8) {
  Rng rng(5);
  for (int i = 0; i < 200; ++i) {
    const Ellipse g = RandomEllipse(rng), p = RandomEllipse(rng);
    const Square q = RandomSquare(rng, g);
    const double expected = NormalisedDivergence(g, p, q);
    const double got = cnn::NormalisedDivergence(ToTensor(OffsetsFromEllipse(g, q)),
                                                 ToTensor(OffsetsFromEllipse(p, q)), 1e-9)
                           .item<double>();
    EXPECT_NEAR(got, expected, 1e-9 * std::max(1.0, expected)) << i;
  }
}

// A box [x, y, w, h] in pixels as the network regresses it at the cell
// (cx0, cy0): [log(w / stride), log(h / stride), (x + w/2 - cx0) / stride,
// (y + h/2 - cy0) / stride].
torch::Tensor CellBox(const Eigen::Vector4d& box, double cx0, double cy0, int stride) {
  torch::Tensor t = torch::zeros({4}, torch::kDouble);
  t[0] = std::log(box(2) / stride);
  t[1] = std::log(box(3) / stride);
  t[2] = (box(0) + box(2) / 2 - cx0) / stride;
  t[3] = (box(1) + box(3) / 2 - cy0) / stride;
  return t;
}

TEST(CnnLoss, OffsetsOnAnotherBoxAreEq1OnThatBoxsQ) {
  Rng rng(11);
  const int stride = 4;
  for (int i = 0; i < 200; ++i) {
    const Ellipse e = RandomEllipse(rng);
    const Eigen::Vector4d gt(e.cx - rng.Uniform(3, 40), e.cy - rng.Uniform(3, 30),
                             rng.Uniform(6, 80), rng.Uniform(6, 60));
    const Eigen::Vector4d other(gt(0) + rng.Uniform(-9, 9), gt(1) + rng.Uniform(-9, 9),
                                gt(2) * rng.Uniform(0.6, 1.5), gt(3) * rng.Uniform(0.6, 1.5));
    const double cx0 = std::floor(gt(0) + gt(2) / 2), cy0 = std::floor(gt(1) + gt(3) / 2);
    const torch::Tensor el = torch::full({}, 2 * std::hypot(e.a, e.b), torch::kDouble);
    const torch::Tensor got = OffsetsOnPredictedBox(
        ToTensor(OffsetsFromEllipse(e, SquareFromBox(gt))), CellBox(gt, cx0, cy0, stride),
        CellBox(other, cx0, cy0, stride), el, stride);
    const Offsets expected = OffsetsFromEllipse(e, SquareFromBox(other));
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(got[j].item<double>(), expected[j], 1e-9) << i;
  }
}

TEST(CnnLoss, CentreBoxIoUIsTheBoxesIoU) {
  const int stride = 4;
  // [0, 10] x [0, 10] and [5, 15] x [0, 10]: 50 / 150.
  const torch::Tensor a = CellBox(Eigen::Vector4d(0, 0, 10, 10), 3, 2, stride);
  const torch::Tensor b = CellBox(Eigen::Vector4d(5, 0, 10, 10), 3, 2, stride);
  EXPECT_NEAR(CentreBoxIoU(a, b, stride).item<double>(), 1.0 / 3, 1e-12);
  EXPECT_NEAR(CentreBoxIoU(a, a, stride).item<double>(), 1.0, 1e-12);
  // Disjoint.
  const torch::Tensor c = CellBox(Eigen::Vector4d(30, 30, 5, 5), 3, 2, stride);
  EXPECT_EQ(CentreBoxIoU(a, c, stride).item<double>(), 0.0);
  // One inside the other: 16 / 100.
  const torch::Tensor d = CellBox(Eigen::Vector4d(2, 3, 4, 4), 3, 2, stride);
  EXPECT_NEAR(CentreBoxIoU(a, d, stride).item<double>(), 0.16, 1e-12);
}

TEST(CnnLoss, DivergenceIsZeroForEqualEllipsesAndGrowsWithError) {
  Rng rng(6);
  const Ellipse g = RandomEllipse(rng);
  const Square q = RandomSquare(rng, g);
  const torch::Tensor d = ToTensor(OffsetsFromEllipse(g, q));
  EXPECT_NEAR(cnn::NormalisedDivergence(d, d).item<double>(), 0, 1e-12);
  Ellipse p = g;
  double last = 0;
  for (double shift : {1.0, 3.0, 9.0}) {
    p.cx = g.cx + shift;
    const double v =
        cnn::NormalisedDivergence(d, ToTensor(OffsetsFromEllipse(p, q))).item<double>();
    EXPECT_GT(v, last);
    last = v;
  }
}

TEST(CnnLoss, RectifiedThetaMatchesEq3) {
  Rng rng(7);
  for (int i = 0; i < 500; ++i) {
    const double g = rng.Uniform(-0.5, 0.5), p = rng.Uniform(-0.5, 0.5);
    const torch::Tensor tg = torch::full({1}, g, torch::kDouble);
    const torch::Tensor tp = torch::full({1}, p, torch::kDouble);
    EXPECT_NEAR(RectifiedThetaDiff(tg, tp).item<double>(), RectifiedThetaOffsetDifference(g, p),
                1e-12);
  }
  // The critical angles: pi/2 against -pi/2 + 0.01 rad is 0.01 rad apart.
  const double g = 0.5, p = -0.5 + 0.01 / kPi;
  EXPECT_NEAR(
      RectifiedThetaDiff(torch::full({1}, g, torch::kDouble), torch::full({1}, p, torch::kDouble))
          .item<double>(),
      -0.01 / kPi, 1e-12);
}

TEST(CnnLoss, OffsetAndObservationLossesAreEq7AndEq9) {
  auto f = [](double d, double a) {
    return OffsetKLLoss(torch::full({1}, d, torch::kDouble), torch::full({1}, a, torch::kDouble))
        .item<double>();
  };
  // |d| <= 1: exp(-a) d^2 / 2 + a / 2; |d| > 1: exp(-a)(|d| - 1/2) + a / 2.
  EXPECT_NEAR(f(0.5, 0), 0.125, 1e-12);
  EXPECT_NEAR(f(-0.5, std::log(4.0)), 0.125 / 4 + 0.5 * std::log(4.0), 1e-12);
  EXPECT_NEAR(f(3, std::log(2.0)), 2.5 / 2 + 0.5 * std::log(2.0), 1e-12);
  // The minimum over alpha of exp(-a) L + a / 2 is at exp(a) = 2 L.
  const double L = 0.125, best = std::log(2 * L);
  EXPECT_LT(f(0.5, best), f(0.5, best + 0.1));
  EXPECT_LT(f(0.5, best), f(0.5, best - 0.1));
  const double obs =
      ObservationLoss(torch::full({1}, 2.0, torch::kDouble), torch::full({1}, 1.0, torch::kDouble))
          .item<double>();
  EXPECT_NEAR(obs, std::exp(-1.0) * 1.5 + 0.5, 1e-12);
}

TEST(CnnLoss, FocalLossIsCenterNets) {
  // One positive at p = sigmoid(0) = 0.5, one negative of target 0 at 0.5:
  // -(log 0.5 * 0.25 + log 0.5 * 0.25) / 1.
  torch::Tensor logits = torch::zeros({1, 1, 1, 2});
  torch::Tensor target = torch::zeros({1, 1, 1, 2});
  target[0][0][0][0] = 1;
  EXPECT_NEAR(FocalLoss(logits, target).item<double>(), -0.5 * std::log(0.5), 1e-6);
}

TEST(CnnLoss, FocalLossTakesNoNegativesOfUnannotatedChannels) {
  // Two channels; channel 1 is not annotated by the image's set: its
  // confident false positive costs nothing, channel 0's does.
  torch::Tensor logits = torch::full({1, 2, 1, 2}, 3.0);
  torch::Tensor target = torch::zeros({1, 2, 1, 2});
  torch::Tensor only0 = torch::tensor({{1.0f, 0.0f}});
  torch::Tensor only1 = torch::tensor({{0.0f, 1.0f}});
  const double p = 1 / (1 + std::exp(-3.0));
  const double one = -std::log(1 - p) * p * p;  // one negative pixel
  EXPECT_NEAR(FocalLoss(logits, target, only0).item<double>(), 2 * one, 1e-5);
  EXPECT_NEAR(FocalLoss(logits, target, only1).item<double>(), 2 * one, 1e-5);
  EXPECT_NEAR(FocalLoss(logits, target).item<double>(), 4 * one, 1e-5);
  EXPECT_NEAR(FocalLoss(logits, target, torch::zeros({1, 2})).item<double>(), 0, 1e-9);
}

TEST(CnnData, TransformEllipseMapsEveryPointOntoTheImageEllipse) {
  Rng rng(8);
  for (int i = 0; i < 100; ++i) {
    const Ellipse e = RandomEllipse(rng);
    Affine m;
    const double s = rng.Uniform(0.5, 2), r = rng.Uniform(-1, 1);
    m.L << s * std::cos(r), -s * std::sin(r), s * std::sin(r), s * std::cos(r);
    if (i % 2) m.L.col(0) *= -1;          // a flip
    m.L(1, 0) += rng.Uniform(-0.2, 0.2);  // and a shear: any affine map
    m.t << rng.Uniform(-50, 50), rng.Uniform(-50, 50);
    const Ellipse t = TransformEllipse(e, m);
    EXPECT_TRUE(IsCanonical(t));
    for (int k = 0; k < 16; ++k) {
      const Eigen::Vector2d p = m(PointAt(e, 2 * kPi * k / 16));
      EXPECT_NEAR(ImplicitValue(t, p), 0, 1e-9) << i << " " << k;
    }
    EXPECT_NEAR(t.area(), e.area() * std::abs(m.L.determinant()), 1e-9 * t.area());
  }
}

TEST(CnnData, LabelsAreTheBoxOfTheTransformedPixelsInsideTheCrop) {
  // A 100 x 80 image with an L-shaped visible region, many augmentations;
  // brute force: transform every visible pixel centre, keep those inside
  // the crop, take their box.
  TrainImage im;
  im.width = 100;
  im.height = 80;
  im.canvas_w = 160;
  im.canvas_h = 128;
  TrainObject o;
  o.ellipse = {40, 40, 30, 20, 0.3};
  std::vector<Eigen::Vector2i> pixels;
  for (int y = 10; y < 70; ++y) {
    const int x0 = 20, x1 = y < 50 ? 30 : 75;
    o.visible.push_back({y, x0, x1});
    for (int x = x0; x <= x1; ++x) pixels.push_back({x, y});
  }
  im.objects.push_back(o);
  Rng rng(9);
  const int S = 96;
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    Augment a;
    a.flip = rng.Uniform() < 0.5;
    a.scale = rng.Uniform(0.6, 1.6);
    a.rotation = rng.Uniform(-0.6, 0.6);
    a.centre << rng.Uniform(0, 160), rng.Uniform(0, 128);
    const Affine m = CropMap(im, a, S, S);
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    int n = 0;
    for (const Eigen::Vector2i& p : pixels) {
      const Eigen::Vector2d q = m(p.cast<double>());
      if (q.x() < -0.5 || q.x() > S - 0.5 || q.y() < -0.5 || q.y() > S - 0.5) continue;
      ++n;
      x0 = std::min(x0, q.x());
      y0 = std::min(y0, q.y());
      x1 = std::max(x1, q.x());
      y1 = std::max(y1, q.y());
    }
    const std::vector<Label> labels = TransformLabels(im, m, S, S);
    if (n == 0) {
      EXPECT_TRUE(labels.empty());
      continue;
    }
    ASSERT_EQ(labels.size(), 1u);
    EXPECT_EQ(labels[0].pixels, n);
    EXPECT_NEAR(labels[0].box(0), x0, 1e-9);
    EXPECT_NEAR(labels[0].box(1), y0, 1e-9);
    EXPECT_NEAR(labels[0].box(0) + labels[0].box(2), x1, 1e-9);
    EXPECT_NEAR(labels[0].box(1) + labels[0].box(3), y1, 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(CnnData, IdentityAugmentationKeepsBopsVisibleBox) {
  // No flip, scale 1, no rotation, the crop covering the canvas: the box is
  // bbox_visib [x0, y0, x1 - x0, y1 - y0] mapped by the base scale.
  TrainImage im;
  im.width = 64;
  im.height = 64;
  im.canvas_w = 128;
  im.canvas_h = 128;
  TrainObject o;
  o.ellipse = {30, 30, 10, 5, 0};
  o.visible = {{20, 25, 35}, {21, 24, 30}};
  im.objects.push_back(o);
  Augment a;
  a.centre << 63.5, 63.5;
  const Affine m = CropMap(im, a, 128, 128);
  const auto labels = TransformLabels(im, m, 128, 128);
  ASSERT_EQ(labels.size(), 1u);
  // x' = 2 x + 0.5 (cv::resize's pixel-centre map at f = 2).
  EXPECT_NEAR(labels[0].box(0), 2 * 24 + 0.5, 1e-9);
  EXPECT_NEAR(labels[0].box(1), 2 * 20 + 0.5, 1e-9);
  EXPECT_NEAR(labels[0].box(2), 2 * (35 - 24), 1e-9);
  EXPECT_NEAR(labels[0].box(3), 2 * 1, 1e-9);
  EXPECT_NEAR(labels[0].ellipse.cx, 60.5, 1e-9);
  EXPECT_NEAR(labels[0].ellipse.a, 20, 1e-9);
}

CnnConfig SmallConfig() {
  CnnConfig c;
  c.input_long = 64;
  c.width = 8;
  c.head = 8;
  c.categories = {"duck", "cup"};
  return c;
}

TEST(CnnModel, RoundTripKeepsOutputs) {
  torch::manual_seed(3);
  EllipseNet net(SmallConfig());
  net->eval();
  const torch::Tensor x = torch::rand({1, 3, 64, 64}) - 0.5;
  const CnnOutput a = net->forward(x);
  EllipseNet back = LoadCnnModelBytes(SaveCnnModelBytes(net), "m.pt");
  const CnnOutput b = back->forward(x);
  EXPECT_TRUE(torch::equal(a.heat, b.heat));
  EXPECT_TRUE(torch::equal(a.reg, b.reg));
  EXPECT_EQ(back->config.categories, SmallConfig().categories);
  EXPECT_EQ(a.heat.size(1), 2);
  EXPECT_EQ(a.heat.size(2), 16);
  EXPECT_EQ(a.reg.size(1), kRegChannels);
}

void ExpectBadInput(const std::string& bytes, const std::string& field) {
  try {
    LoadCnnModelBytes(bytes, "model.pt");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
    EXPECT_EQ(e.file(), "model.pt");
    // The field named, or a part of it ("weights" for "weights.stem.0.weight").
    EXPECT_EQ(e.field().substr(0, field.size()), field) << e.what();
    if (field.empty()) {
      EXPECT_EQ(e.field(), "") << e.what();
    }
  }
}

TEST(CnnModel, OtherFormatsArchitecturesAndCorruptFilesAreRefused) {
  torch::manual_seed(3);
  EllipseNet net(SmallConfig());
  const std::string good = SaveCnnModelBytes(net);
  ExpectBadInput("", "");
  ExpectBadInput("{\"format\": \"occbench-ellipse-unc/1\"}", "");
  ExpectBadInput(good.substr(0, good.size() / 2), "");
  {
    torch::serialize::OutputArchive a;
    a.write("format", c10::IValue(std::string("occbench-ellipse-cnn/0")));
    std::ostringstream s;
    a.save_to(s);
    ExpectBadInput(s.str(), "format");
  }
  {
    torch::serialize::OutputArchive a;
    a.write("format", c10::IValue(std::string(kCnnModelFormat)));
    Json c = CnnConfigToJson(SmallConfig());
    c["arch"] = "resnet50-fpn/1";
    a.write("config", c10::IValue(c.dump()));
    std::ostringstream s;
    a.save_to(s);
    ExpectBadInput(s.str(), "config.arch");
  }
  {
    // The right tags over weights of another width.
    CnnConfig wide = SmallConfig();
    wide.width = 16;
    EllipseNet other(wide);
    torch::serialize::OutputArchive a;
    a.write("format", c10::IValue(std::string(kCnnModelFormat)));
    a.write("config", c10::IValue(CnnConfigToJson(SmallConfig()).dump()));
    torch::serialize::OutputArchive w;
    other->save(w);
    a.write("weights", w);
    std::ostringstream s;
    a.save_to(s);
    ExpectBadInput(s.str(), "weights");
  }
}

TEST(CnnModel, RecalibrationFactorsRoundTripAndBadOnesAreRefused) {
  torch::manual_seed(3);
  CnnConfig config = SmallConfig();
  const std::string cat = config.categories[0];
  config.calibration = {{"coverage", 0.68}, {"sigma_scale", {{cat, {1.5, 2, 1, 1, 0.5, 3}}}}};
  EllipseNet net(config);
  EllipseNet back = LoadCnnModelBytes(SaveCnnModelBytes(net), "m.pt");
  ASSERT_EQ(back->config.sigma_scale.count(cat), 1u);
  EXPECT_EQ(back->config.sigma_scale.at(cat)[1], 2.0);
  EXPECT_EQ(back->config.sigma_scale.at(cat)[5], 3.0);
  EXPECT_EQ(back->config.calibration, config.calibration);
  // A model without recalibration has none (sigmas as predicted).
  EllipseNet plain(SmallConfig());
  EXPECT_TRUE(LoadCnnModelBytes(SaveCnnModelBytes(plain), "m.pt")->config.sigma_scale.empty());
  const auto refused = [&](const Json& calibration, const std::string& field) {
    try {
      ParseSigmaScale(calibration, config.categories, "m.pt");
      ADD_FAILURE() << "accepted " << calibration.dump();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_EQ(e.file(), "m.pt");
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  const std::string f = "config.calibration.sigma_scale";
  refused({{"coverage", 0.68}}, f);
  refused({{"sigma_scale", {{"teapot-nobody-has", {1, 1, 1, 1, 1, 1}}}}}, f + ".teapot-nobody-has");
  refused({{"sigma_scale", {{cat, {1, 1, 1}}}}}, f + "." + cat);
  refused({{"sigma_scale", {{cat, {1, 1, 1, 1, 1, 0}}}}}, f + "." + cat);
  refused({{"sigma_scale", {{cat, {1, 1, 1, 1, 1, -2}}}}}, f + "." + cat);
  refused({{"sigma_scale", {{cat, {1, 1, 1, 1, "x", 1}}}}}, f + "." + cat);
}

// The flip test averages a pass on the image with a pass on its mirror
// image mapped back, so a mirrored image must give the mirrored detections:
// the same scores and categories, centres at W - 1 - cx, angles negated.
// Any wrong cell mapping, or a mirrored channel not negated (the sub-cell x
// offset, dx, dtheta), breaks that symmetry. Without the flip test an
// untrained network has no such symmetry: the check is shown to fail.
std::vector<Detection> MirroredDetections(bool flip_test, int* matched, int* total) {
  torch::manual_seed(11);
  EllipseNet net(SmallConfig());
  net->eval();
  Rng rng(5);
  ImageRgb8 image{64, 48, std::vector<uint8_t>(64 * 48 * 3)};
  for (uint8_t& v : image.data) v = static_cast<uint8_t>(rng.UniformInt(0, 255));
  ImageRgb8 mirror = image;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c)
        mirror.data[3 * (y * 64 + x) + c] = image.data[3 * (y * 64 + 63 - x) + c];
  CnnDetectOptions o;
  o.flip_test = flip_test;
  o.uncalibrated = true;
  const std::vector<Detection> a = DetectImage(net, image, 0, 0, o);
  const std::vector<Detection> b = DetectImage(net, mirror, 0, 0, o);
  *matched = 0;
  *total = static_cast<int>(b.size());
  for (const Detection& d : b) {
    for (const Detection& e : a) {
      const Ellipse& p = *d.ellipse;
      const Ellipse& q = *e.ellipse;
      if (d.category == e.category && std::abs(d.score - e.score) < 1e-6 &&
          std::abs(p.cx - (63 - q.cx)) < 1e-3 && std::abs(p.cy - q.cy) < 1e-3 &&
          std::abs(p.a - q.a) < 1e-3 && std::abs(p.b - q.b) < 1e-3 &&
          std::abs(RectifiedAngleDifference(p.theta, -q.theta)) < 1e-4 &&
          std::abs((*d.sigma_obs) - (*e.sigma_obs)) < 1e-6 * (*e.sigma_obs)) {
        ++*matched;
        break;
      }
    }
  }
  return b;
}

TEST(CnnDetect, TheFlipTestGivesMirroredDetectionsOfAMirroredImage) {
  int matched = 0, total = 0;
  MirroredDetections(true, &matched, &total);
  EXPECT_GE(total, 10);
  EXPECT_EQ(matched, total);
  MirroredDetections(false, &matched, &total);
  EXPECT_GE(total, 10);
  EXPECT_LT(matched, total / 2);
}

}  // namespace
}  // namespace occ::cnn
