#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <set>
#include <thread>

#include "dataset/estimates_file.h"
#include "dataset/image_file.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/models.h"
#include "detector/cnn/cnn_data.h"
#include "detector/cnn/cnn_infer.h"
#include "geometry/iou.h"
#include "util/error.h"
#include "util/threads.h"

namespace occ::cnn {
namespace {

Ellipse Unmap(const Ellipse& e, double fx, double fy) {
  // canvas -> dataset pixels: x = (x' - (f - 1) / 2) / f per axis.
  Affine m;
  m.L << 1 / fx, 0, 0, 1 / fy;
  m.t << -(fx - 1) / 2 / fx, -(fy - 1) / 2 / fy;
  return TransformEllipse(e, m);
}

std::vector<Detection> Suppress(std::vector<Detection> dets, double nms_iou) {
  std::stable_sort(dets.begin(), dets.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<Detection> kept;
  for (const Detection& d : dets) {
    bool dup = false;
    for (const Detection& k : kept) {
      if (k.category == d.category && EllipseIoU(*k.ellipse, *d.ellipse) > nms_iou) {
        dup = true;
        break;
      }
    }
    if (!dup) kept.push_back(d);
  }
  return kept;
}

}  // namespace

torch::Tensor InputTensor(const ImageRgb8& rgb, int input_long, int* canvas_w, int* canvas_h) {
  const double f = BaseScale(rgb.width, rgb.height, input_long);
  const int cw = std::max(1, int(std::lround(rgb.width * f)));
  const int ch = std::max(1, int(std::lround(rgb.height * f)));
  const cv::Mat src(rgb.height, rgb.width, CV_8UC3, const_cast<uint8_t*>(rgb.data.data()));
  cv::Mat dst;
  cv::resize(src, dst, cv::Size(cw, ch), 0, 0, f < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  const int pw = (cw + 31) / 32 * 32, ph = (ch + 31) / 32 * 32;
  torch::Tensor t = torch::zeros({1, 3, ph, pw});
  auto acc = t.accessor<float, 4>();
  for (int y = 0; y < ch; ++y) {
    const uint8_t* row = dst.ptr<uint8_t>(y);
    for (int x = 0; x < cw; ++x) {
      for (int c = 0; c < 3; ++c) acc[0][c][y][x] = row[3 * x + c] / 255.f - 0.5f;
    }
  }
  *canvas_w = cw;
  *canvas_h = ch;
  return t;
}

std::vector<Detection> DetectImage(EllipseNet& net, const ImageRgb8& rgb, int scene_id, int im_id,
                                   const CnnDetectOptions& o, const std::vector<bool>* allowed) {
  int cw = 0, ch = 0;
  const torch::Tensor x = InputTensor(rgb, net->config.input_long, &cw, &ch);
  CnnOutput out;
  {
    torch::NoGradGuard g;
    out = net->forward(x);
  }
  torch::Tensor heat = torch::sigmoid(out.heat);
  if (o.flip_test) {
    torch::NoGradGuard g;
    // The canvas mirrored into [P - cw, P), P = cw rounded up to a cell:
    // canvas pixel x goes to P - 1 - x, so cell gx's centre 4 gx + 1.5 goes
    // to the centre of cell P/4 - 1 - gx, and a centre's sub-cell x offset
    // changes sign.
    const int64_t P = (cw + kStride - 1) / kStride * kStride, cells = P / kStride;
    torch::Tensor xf = torch::zeros_like(x);
    xf.narrow(3, P - cw, cw).copy_(x.narrow(3, 0, cw).flip({3}));
    const CnnOutput f = net->forward(xf);
    const torch::Tensor hf = torch::sigmoid(f.heat).narrow(3, 0, cells).flip({3});
    torch::Tensor rf = f.reg.narrow(3, 0, cells).flip({3}).clone();
    for (const int c : {int(kRegOffX), int(kRegDelta + kDx), int(kRegDelta + kDtheta)})
      rf.select(1, c).neg_();
    torch::Tensor h0 = heat.narrow(3, 0, cells), r0 = out.reg.narrow(3, 0, cells);
    // dtheta has period 1 (an axis angle): the mirrored value is moved to
    // within half a period of the first before the mean.
    const torch::Tensor t0 = r0.select(1, kRegDelta + kDtheta);
    torch::Tensor tf = rf.select(1, kRegDelta + kDtheta);
    tf.sub_(torch::round(tf - t0));
    h0.add_(hf).mul_(0.5);
    r0.add_(rf).mul_(0.5);
  }
  if (allowed) {
    // Categories the dataset does not have take no place among the top k.
    torch::Tensor m = torch::zeros({1, heat.size(1), 1, 1});
    for (size_t c = 0; c < allowed->size(); ++c) m[0][c][0][0] = (*allowed)[c] ? 1.f : 0.f;
    heat = heat * m;
  }
  const torch::Tensor peaks = torch::max_pool2d(heat, {3, 3}, {1, 1}, {1, 1});
  const torch::Tensor keep = heat.eq(peaks).to(heat.dtype()) * heat;
  const int64_t C = heat.size(1), H = heat.size(2), W = heat.size(3);
  const int64_t k = std::min<int64_t>(o.max_dets, C * H * W);
  const auto top = torch::topk(keep.view({-1}), k);
  const torch::Tensor scores = std::get<0>(top).contiguous();
  const torch::Tensor idx = std::get<1>(top).contiguous();
  const torch::Tensor reg = out.reg[0].contiguous();
  auto r = reg.accessor<float, 3>();
  const float* sc = scores.data_ptr<float>();
  const int64_t* id = idx.data_ptr<int64_t>();
  const double fx = double(cw) / rgb.width, fy = double(ch) / rgb.height;
  std::vector<Detection> dets;
  for (int64_t i = 0; i < k; ++i) {
    if (!(sc[i] >= o.min_score)) break;  // descending
    const int64_t c = id[i] / (H * W), cell = id[i] % (H * W);
    if (allowed && !(*allowed)[c]) continue;  // (score 0: below min_score)
    const int64_t gy = cell / W, gx = cell % W;
    if (gx * kStride >= cw || gy * kStride >= ch) continue;  // padding
    const double cx = kStride * (gx + r[kRegOffX][gy][gx]) + 1.5;
    const double cy = kStride * (gy + r[kRegOffY][gy][gx]) + 1.5;
    const double w = kStride * std::exp(std::clamp<double>(r[kRegLogW][gy][gx], -5, 8));
    const double h = kStride * std::exp(std::clamp<double>(r[kRegLogH][gy][gx], -5, 8));
    Offsets delta;
    std::array<double, 6> sigma;
    for (int j = 0; j < 6; ++j) {
      delta[j] = r[kRegDelta + j][gy][gx];
      sigma[j] = std::exp(0.5 * std::clamp<double>(r[kRegAlpha + j][gy][gx], -30, 30));
    }
    const Square q_canvas = SquareFromBox(Eigen::Vector4d(cx - w / 2, cy - h / 2, w, h));
    const std::optional<Ellipse> e = EllipseFromOffsets(delta, q_canvas);
    if (!e) continue;
    Detection d;
    d.scene_id = scene_id;
    d.im_id = im_id;
    d.category = net->config.categories[c];
    d.score = sc[i];
    // Box corners back to dataset pixels (the map is a scale per axis).
    const double x0 = (cx - w / 2 - (fx - 1) / 2) / fx;
    const double y0 = (cy - h / 2 - (fy - 1) / 2) / fy;
    d.bbox << x0, y0, w / fx, h / fy;
    d.ellipse = Unmap(*e, fx, fy);
    d.q = SquareFromBox(d.bbox);
    d.offsets = OffsetsFromEllipse(*d.ellipse, *d.q);
    if (!o.uncalibrated) {
      const auto f = net->config.sigma_scale.find(d.category);
      if (f != net->config.sigma_scale.end()) {
        for (int j = 0; j < 6; ++j) sigma[j] *= f->second[j];
      }
    }
    d.sigma = sigma;
    d.sigma_obs = std::exp(0.5 * std::clamp<double>(r[kRegAlphaD][gy][gx], -30, 30));
    dets.push_back(d);
  }
  return Suppress(std::move(dets), o.nms_iou);
}

std::vector<bool> DatasetCategories(const EllipseNet& net, const std::filesystem::path& dir,
                                    std::vector<std::string>* unknown) {
  const ModelCategories cats = ReadModelCategories(dir);
  std::set<std::string> names;
  for (const auto& [obj_id, c] : cats) names.insert(c);
  const std::vector<std::string>& mine = net->config.categories;
  std::vector<bool> allowed(mine.size(), false);
  bool any = false;
  for (size_t c = 0; c < mine.size(); ++c) {
    allowed[c] = names.count(mine[c]) > 0;
    any |= allowed[c];
  }
  unknown->clear();
  for (const std::string& n : names) {
    if (std::find(mine.begin(), mine.end(), n) == mine.end()) unknown->push_back(n);
  }
  if (!any) {
    std::string list;
    for (const std::string& c : mine) list += (list.empty() ? "" : ", ") + c;
    throw BadInput(ModelsInfoPath(dir).string(), "category",
                   "none of the dataset's categories is one the ellipse-cnn "
                   "model detects (" +
                       list + ")");
  }
  return allowed;
}

std::vector<Detection> DetectDataset(EllipseNet& net, const std::filesystem::path& dir,
                                     const CnnDetectOptions& o, int* images,
                                     std::vector<std::string>* unknown) {
  std::vector<std::string> missing;
  const std::vector<bool> allowed = DatasetCategories(net, dir, &missing);
  if (unknown) *unknown = missing;
  struct Item {
    int scene_id, im_id;
    std::filesystem::path rgb;
  };
  std::vector<Item> items;
  for (const auto& [scene_id, scene_dir] : ListScenes(dir)) {
    const SceneCamera cams = ReadSceneCamera(scene_dir / kSceneCameraName);
    for (const auto& [im_id, cam] : cams) {
      const std::filesystem::path p = RgbPath(scene_dir, im_id);
      if (!std::filesystem::is_regular_file(p)) {
        // An annotated BOP dataset may hold JPEG or gray/ images instead.
        const std::string other = FindImageFile(scene_dir, im_id);
        throw BadInput(p.string(), "",
                       other.empty() ? "missing: ellipse-cnn reads the RGB image of every "
                                       "image in scene_camera.json"
                                     : "missing: ellipse-cnn reads RGB PNG images (rgb/*.png); "
                                       "this dataset has " +
                                           other);
      }
      items.push_back({scene_id, im_id, p});
    }
  }
  // One image per task, each network pass on one thread (torch's own
  // threads set to 1 by RunCnnDetector): images in parallel rather than
  // the operations of one image, so that torch's OpenMP team never waits on
  // a core another process holds, and the bytes do not depend on the thread
  // count (every image is computed the same way whatever runs beside it).
  std::vector<std::vector<Detection>> per(items.size());
  std::vector<std::exception_ptr> errors(items.size());
  const ThreadLimit limit(o.threads);
  tbb::enumerable_thread_specific<PngScratch> png;  // the PNG reader's, per thread
  tbb::parallel_for(size_t(0), items.size(), [&](size_t i) {
    try {
      const ImageRgb8 rgb = ReadPngRgb8(items[i].rgb, &png.local());
      per[i] = DetectImage(net, rgb, items[i].scene_id, items[i].im_id, o, &allowed);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  });
  // The first failing image in (scene, image) order, whatever ran first.
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  std::vector<Detection> all;
  for (const std::vector<Detection>& d : per) all.insert(all.end(), d.begin(), d.end());
  if (images) *images = static_cast<int>(items.size());
  return all;
}

DetectionsFile RunCnnDetector(const std::filesystem::path& dir, const CnnDetectOptions& o,
                              CnnDetectSummary* summary) {
  if (!(o.min_score >= 0 && o.min_score < 1)) {
    throw BadInput("", "--min-score", "expected a score in [0, 1)");
  }
  if (!(o.nms_iou > 0 && o.nms_iou <= 1)) {
    throw BadInput("", "--nms-iou", "expected an IoU in (0, 1]");
  }
  if (o.max_dets < 1) throw BadInput("", "--max-dets", "expected >= 1");
  EllipseNet net = o.model.empty() ? DefaultCnnModel() : ReadCnnModel(o.model);
  net->eval();
  SetTorchThreads(1);  // images in parallel instead (DetectDataset)
  DetectionsFile f;
  f.method = "ellipse-cnn";
  f.dataset = DatasetHash(dir);
  f.params["model"] = o.model.empty() ? "bundled default" : o.model.string();
  f.params["min_score"] = o.min_score;
  f.params["max_dets"] = o.max_dets;
  f.params["nms_iou"] = o.nms_iou;
  const bool recalibrated = !o.uncalibrated && !net->config.sigma_scale.empty();
  f.params["sigma_recalibrated"] = recalibrated;
  f.params["flip_test"] = o.flip_test;
  // Whether the factors applied were fitted on flip-test detections (a
  // model file from before the flip test does not say).
  const Json& cal = net->config.calibration;
  if (recalibrated && cal.is_object() && cal.contains("flip_test"))
    f.params["calibration_flip_test"] = cal.at("flip_test");
  const auto t0 = std::chrono::steady_clock::now();
  int images = 0;
  std::vector<std::string> unknown;
  f.detections = DetectDataset(net, dir, o, &images, &unknown);
  // What the model cannot find here: scored as missed.
  f.params["categories"] = net->config.categories;
  f.params["categories_not_detected"] = unknown;
  if (summary) {
    summary->images = images;
    summary->detections = static_cast<int>(f.detections.size());
    summary->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return f;
}

}  // namespace occ::cnn
