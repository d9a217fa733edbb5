#include "detector/cnn/cnn_train.h"

#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <sstream>

#include "dataset/atomic_io.h"
#include "detector/cnn/cnn_data.h"
#include "detector/cnn/cnn_infer.h"
#include "detector/cnn/cnn_loss.h"
#include "detector/cnn/cnn_net.h"
#include "util/error.h"
#include "util/random.h"
#include "util/threads.h"

namespace occ::cnn {
namespace {

constexpr int kMaxObjects = 64;  // per crop
constexpr int kTargets = 11;
// --offset-box predicted: an object's offsets are taken on its predicted
// box when that box overlaps the GT box by at least this IoU (as a two-stage
// detector's proposals are matched), on the GT box otherwise.
constexpr double kPredictedBoxMinIoU = 0.5;

struct Batch {
  torch::Tensor images;    // [N, 3, S, S]
  torch::Tensor heat;      // [N, C, S/4, S/4]
  torch::Tensor channels;  // [N, C]: 1 where the image's set annotates c
  torch::Tensor index;     // [N, K] cell index
  torch::Tensor mask;      // [N, K] 1 for a real object
  // [N, K, kTargets]: logw, logh, offx, offy, delta[6] on the GT box's Q,
  // then El = 2 sqrt(a^2 + b^2) of the GT ellipse (px).
  torch::Tensor target;
  int objects = 0;
};

// CenterNet's Gaussian radius for a box of h x w cells (min overlap 0.7).
double GaussianRadius(double h, double w) {
  const double o = 0.7;
  const double b1 = h + w, c1 = w * h * (1 - o) / (1 + o);
  const double r1 = (b1 + std::sqrt(b1 * b1 - 4 * c1)) / 2;
  const double b2 = 2 * (h + w), c2 = (1 - o) * w * h;
  const double r2 = (b2 + std::sqrt(b2 * b2 - 16 * c2)) / 2;
  const double a3 = 4 * o, b3 = -2 * o * (h + w), c3 = (o - 1) * w * h;
  const double r3 = (b3 + std::sqrt(b3 * b3 - 4 * a3 * c3)) / 2;
  return std::min({r1, r2, r3});
}

void Splat(float* heat, int W, int H, int cx, int cy, double radius) {
  const int r = std::max(0, static_cast<int>(radius));
  const double sigma = (2 * r + 1) / 6.0;
  for (int y = std::max(0, cy - r); y <= std::min(H - 1, cy + r); ++y) {
    for (int x = std::max(0, cx - r); x <= std::min(W - 1, cx + r); ++x) {
      const double d2 = double(x - cx) * (x - cx) + double(y - cy) * (y - cy);
      const float g = static_cast<float>(std::exp(-d2 / (2 * sigma * sigma)));
      float& v = heat[size_t(y) * W + x];
      v = std::max(v, g);
    }
  }
}

struct Sets {
  std::vector<TrainSet> sets;
  std::vector<std::string> categories;
  int images = 0;
};

Batch MakeBatch(const Sets& data, const CnnTrainOptions& o, int iteration) {
  const int N = o.batch, S = o.crop, G = S / kStride;
  const int C = static_cast<int>(data.categories.size());
  Batch b;
  b.images = torch::zeros({N, 3, S, S});
  b.heat = torch::zeros({N, C, G, G});
  b.channels = torch::zeros({N, C});
  b.index = torch::zeros({N, kMaxObjects}, torch::kLong);
  b.mask = torch::zeros({N, kMaxObjects});
  b.target = torch::zeros({N, kMaxObjects, kTargets});
  std::vector<int> counts(N, 0);
  tbb::parallel_for(0, N, [&](int n) {
    Rng rng(DeriveSeed(o.seed, static_cast<uint64_t>(iteration), static_cast<uint64_t>(n),
                       Purpose::kDetectorTraining));
    const TrainSet& set = data.sets[rng.UniformInt(0, int64_t(data.sets.size()) - 1)];
    const TrainImage& im = set.images[rng.UniformInt(0, int64_t(set.images.size()) - 1)];
    float* channels = b.channels.data_ptr<float>() + size_t(n) * C;
    for (const int c : set.annotated) channels[c] = 1.0f;
    Augment a;
    a.flip = rng.Uniform() < 0.5;
    a.scale = std::exp(rng.Uniform(std::log(0.7), std::log(1.4)));
    a.rotation = rng.Uniform(-1, 1) * (15.0 * 3.14159265358979 / 180);
    // The crop's centre: anywhere that keeps most of the crop on the image.
    const double half = S / (2 * a.scale);
    for (int k = 0; k < 2; ++k) {
      const double extent = k == 0 ? im.canvas_w : im.canvas_h;
      const double lo = std::min(half, extent / 2) - 0.15 * half;
      const double hi = std::max(extent - half, extent / 2) + 0.15 * half;
      a.centre(k) = rng.Uniform(lo, hi);
    }
    const double gain = rng.Uniform(0.75, 1.25);
    const double bias = rng.Uniform(-0.1, 0.1);
    const Affine m = CropMap(im, a, S, S);
    const std::vector<uint8_t> px = WarpCrop(im, m, S, S);
    float* dst = b.images[n].data_ptr<float>();
    const size_t plane = size_t(S) * S;
    for (size_t i = 0; i < plane; ++i) {
      for (int c = 0; c < 3; ++c) {
        const float v = px[3 * i + c] / 255.f;
        dst[c * plane + i] =
            static_cast<float>(std::clamp(0.5 + gain * (v - 0.5) + bias, 0.0, 1.0) - 0.5);
      }
    }
    const std::vector<Label> labels = TransformLabels(im, m, S, S);
    float* heat = b.heat[n].data_ptr<float>();
    int64_t* index = b.index[n].data_ptr<int64_t>();
    float* mask = b.mask[n].data_ptr<float>();
    float* target = b.target[n].data_ptr<float>();
    int k = 0;
    for (const Label& l : labels) {
      if (k == kMaxObjects) break;
      const double w = l.box(2), h = l.box(3);
      const double cx = l.box(0) + w / 2, cy = l.box(1) + h / 2;
      const double gx = (cx - 1.5) / kStride, gy = (cy - 1.5) / kStride;
      const int ix = std::clamp(int(std::lround(gx)), 0, G - 1);
      const int iy = std::clamp(int(std::lround(gy)), 0, G - 1);
      const Square q = SquareFromBox(l.box);
      if (!(q.l > 0)) continue;  // one pixel: no Q (as the detectors)
      Splat(heat + size_t(l.category) * G * G, G, G, ix, iy,
            GaussianRadius(h / kStride, w / kStride));
      const Offsets d = OffsetsFromEllipse(l.ellipse, q);
      index[k] = int64_t(iy) * G + ix;
      mask[k] = 1;
      float* t = target + kTargets * k;
      t[0] = static_cast<float>(std::log(std::max(w, 1.0) / kStride));
      t[1] = static_cast<float>(std::log(std::max(h, 1.0) / kStride));
      t[2] = static_cast<float>(gx - ix);
      t[3] = static_cast<float>(gy - iy);
      for (int j = 0; j < 6; ++j) t[4 + j] = static_cast<float>(d[j]);
      t[10] = static_cast<float>(2 * std::hypot(l.ellipse.a, l.ellipse.b));
      ++k;
    }
    counts[n] = k;
  });
  for (int c : counts) b.objects += c;
  return b;
}

struct Losses {
  torch::Tensor total, heat, box, offsets, obs;
};

Losses ComputeLosses(const CnnOutput& out, const Batch& b, bool on_predicted_box) {
  Losses l;
  l.heat = FocalLoss(out.heat, b.heat, b.channels);
  const int64_t N = out.reg.size(0), R = out.reg.size(1);
  const torch::Tensor flat = out.reg.view({N, R, -1});
  const torch::Tensor idx = b.index.unsqueeze(1).expand({N, R, b.index.size(1)});
  const torch::Tensor pred = flat.gather(2, idx).permute({0, 2, 1});  // N,K,R
  const torch::Tensor m = b.mask;
  const torch::Tensor n = m.sum().clamp_min(1);
  const torch::Tensor size_l1 =
      (pred.narrow(2, kRegLogW, 2) - b.target.narrow(2, 0, 2)).abs().sum(2);
  const torch::Tensor off_l1 =
      (pred.narrow(2, kRegOffX, 2) - b.target.narrow(2, 2, 2)).abs().sum(2);
  l.box = ((size_l1 + off_l1) * m).sum() / n;
  const torch::Tensor delta_p = pred.narrow(2, kRegDelta, 6);
  torch::Tensor delta_g = b.target.narrow(2, 4, 6);
  if (on_predicted_box) {
    const torch::Tensor box = pred.narrow(2, kRegLogW, 4).detach();
    const torch::Tensor gt_box = b.target.narrow(2, 0, 4);
    const torch::Tensor on_pred =
        OffsetsOnPredictedBox(delta_g, gt_box, box, b.target.select(2, 10), kStride);
    const torch::Tensor iou = CentreBoxIoU(box, gt_box, kStride);
    // Padding slots (mask 0, El 0) keep their zero targets: 0 * NaN is NaN.
    const torch::Tensor use = (iou >= kPredictedBoxMinIoU).logical_and(m > 0);
    delta_g = torch::where(use.unsqueeze(-1), on_pred, delta_g);
  }
  const torch::Tensor alpha = pred.narrow(2, kRegAlpha, 6).clamp(-16, 8);
  const torch::Tensor alpha_d = pred.select(2, kRegAlphaD).clamp(-16, 8);
  l.offsets = (OffsetKLLoss(OffsetDiff(delta_g, delta_p), alpha).sum(2) * m).sum() / n;
  const torch::Tensor div = NormalisedDivergence(delta_g, delta_p);
  l.obs = (ObservationLoss(div, alpha_d) * m).sum() / n;
  l.total = l.heat + l.box + l.offsets + l.obs;
  return l;
}

// A linear warm-up over the first 200 iterations (a tenth of a short run),
// then a cosine decay to 2% of the rate.
double LearningRate(const CnnTrainOptions& o, int it) {
  const int kWarmup = std::max(1, std::min(200, o.iterations / 10));
  if (it < kWarmup) return o.lr * (it + 1) / kWarmup;
  const double t = double(it - kWarmup) / std::max(1, o.iterations - kWarmup);
  return o.lr * (0.02 + 0.98 * 0.5 * (1 + std::cos(3.14159265358979 * t)));
}

// What a checkpoint must agree on to be resumed.
Json OptionsJson(const CnnTrainOptions& o, const Sets& data) {
  Json sets = Json::array();
  for (const TrainSet& s : data.sets) {
    sets.push_back({{"path", s.dir.string()},
                    {"dataset", s.hash},
                    {"images", s.images.size()},
                    {"objects", s.objects}});
  }
  return {{"data", sets},
          {"iterations", o.iterations},
          {"batch", o.batch},
          {"crop", o.crop},
          {"input_long", o.input_long},
          {"width", o.width},
          {"head", o.head},
          {"lr", o.lr},
          {"ema", o.ema},
          {"offset_box", o.offsets_on_predicted_box ? "predicted" : "gt"},
          {"seed", o.seed},
          {"categories", data.categories}};
}

// ema <- d ema + (1 - d) net for every floating-point parameter and buffer
// (the batch norms' running statistics); integer buffers (batches tracked)
// are copied.
void UpdateAverage(EllipseNet& ema, EllipseNet& net, double d) {
  torch::NoGradGuard g;
  auto src = net->named_parameters(), dst = ema->named_parameters();
  for (auto& p : dst) p.value().mul_(d).add_(src[p.key()], 1 - d);
  auto srcb = net->named_buffers(), dstb = ema->named_buffers();
  for (auto& b : dstb) {
    const torch::Tensor& from = srcb[b.key()];
    if (b.value().is_floating_point()) {
      b.value().mul_(d).add_(from, 1 - d);
    } else {
      b.value().copy_(from);
    }
  }
}

// The average's decay at iteration it: ramped so that the first iterates
// (random weights) leave the average quickly.
double AverageDecay(const CnnTrainOptions& o, int it) {
  return std::min(o.ema, (1.0 + it) / (10.0 + it));
}

void WriteCheckpoint(const std::filesystem::path& path, EllipseNet& net, EllipseNet& ema,
                     torch::optim::Adam& optim, int next_iteration, const Json& options,
                     const Json& history) {
  torch::serialize::OutputArchive a;
  a.write("format", c10::IValue(std::string(kCnnCheckpointFormat)));
  a.write("options", c10::IValue(options.dump()));
  a.write("history", c10::IValue(history.dump()));
  a.write("iteration", c10::IValue(int64_t(next_iteration)));
  a.write("model", c10::IValue(SaveCnnModelBytes(net)));
  a.write("average", c10::IValue(SaveCnnModelBytes(ema)));
  torch::serialize::OutputArchive opt;
  optim.save(opt);
  a.write("optimizer", opt);
  std::ostringstream out;
  a.save_to(out);
  WriteFileAtomic(path, out.str());
}

void Check(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw BadInput("", field, what);
}

std::string Clock(double s) {
  char buf[32];
  const int t = static_cast<int>(std::max(0.0, s));
  std::snprintf(buf, sizeof buf, "%d:%02d:%02d", t / 3600, t / 60 % 60, t % 60);
  return buf;
}

// The model without the heatmap channels of categories that no training set
// annotates (the occluder models' categories in models_info.json): nothing
// taught those channels, so they would only report noise.
EllipseNet PruneCategories(EllipseNet& net, const std::vector<int>& keep) {
  CnnConfig c = net->config;
  c.categories.clear();
  for (int k : keep) c.categories.push_back(net->config.categories[k]);
  EllipseNet out(c);
  torch::NoGradGuard g;
  const torch::Tensor index = torch::tensor(std::vector<int64_t>(keep.begin(), keep.end()));
  auto src = net->named_parameters(), dst = out->named_parameters();
  for (auto& p : dst) {
    const torch::Tensor& from = src[p.key()];
    p.value().copy_(p.value().sizes() == from.sizes() ? from : from.index_select(0, index));
  }
  auto srcb = net->named_buffers(), dstb = out->named_buffers();
  for (auto& b : dstb) b.value().copy_(srcb[b.key()]);
  out->eval();
  return out;
}

}  // namespace

std::filesystem::path CheckpointPath(const std::filesystem::path& out) {
  return out.string() + ".checkpoint";
}

CnnTrainSummary TrainCnn(const CnnTrainOptions& o) {
  Check(!o.data.empty(), "--data", "give at least one training dataset");
  Check(o.iterations >= 1 && o.iterations <= 10000000, "--iterations", "expected 1 to 10000000");
  Check(o.batch >= 1 && o.batch <= 256, "--batch", "expected 1 to 256");
  Check(o.crop >= 32 && o.crop <= 1024 && o.crop % 32 == 0, "--crop",
        "expected a multiple of 32 in [32, 1024]");
  Check(o.input_long >= 32 && o.input_long <= 2048, "--input-long", "expected 32 to 2048");
  Check(o.width >= 4 && o.width <= 256, "--width", "expected 4 to 256");
  Check(o.head >= 4 && o.head <= 256, "--head", "expected 4 to 256");
  Check(o.lr > 0 && o.lr < 1, "--lr", "expected a rate in (0, 1)");
  Check(o.ema >= 0 && o.ema < 1, "--ema", "expected a decay in [0, 1)");
  SetTorchThreads(o.threads);
  const ThreadLimit control(o.threads);
  Sets data;
  for (const std::filesystem::path& d : o.data) {
    data.sets.push_back(LoadTrainSet(d, o.input_long, &data.categories, true, o.threads));
    if (data.sets.back().images.empty()) {
      throw BadInput(d.string(), "", "no images to train on");
    }
    data.images += static_cast<int>(data.sets.back().images.size());
  }
  const Json options = OptionsJson(o, data);

  CnnConfig config;
  config.input_long = o.input_long;
  config.width = o.width;
  config.head = o.head;
  config.categories = data.categories;
  torch::manual_seed(o.seed);
  EllipseNet net(config);
  EllipseNet ema = LoadCnnModelBytes(SaveCnnModelBytes(net), "");
  int start = 0;
  std::unique_ptr<torch::serialize::InputArchive> saved_optim;
  Json history = Json::array();
  if (!o.resume.empty()) {
    const std::string file = o.resume.string();
    if (!std::filesystem::is_regular_file(o.resume)) {
      throw BadInput(file, "", "no such checkpoint");
    }
    torch::serialize::InputArchive a;
    try {
      a.load_from(file);
    } catch (const c10::Error&) {
      throw BadInput(file, "", "not an ellipse-cnn checkpoint");
    }
    c10::IValue format, saved, hist, iter, model, average;
    if (!a.try_read("format", format) || !format.isString() ||
        format.toStringRef() != kCnnCheckpointFormat) {
      throw BadInput(file, "format", std::string("expected ") + kCnnCheckpointFormat);
    }
    a.read("options", saved);
    const Json prev = Json::parse(saved.toStringRef());
    for (const auto& [key, value] : options.items()) {
      if (!prev.contains(key) || prev.at(key) != value) {
        throw BadInput(file, "options." + key,
                       "the checkpoint was made with " +
                           (prev.contains(key) ? prev.at(key).dump() : "none") + ", this run has " +
                           value.dump() + " (resume with the same options and data)");
      }
    }
    a.read("history", hist);
    history = Json::parse(hist.toStringRef());
    a.read("iteration", iter);
    start = static_cast<int>(iter.toInt());
    a.read("model", model);
    net = LoadCnnModelBytes(model.toStringRef(), file);
    if (!a.try_read("average", average) || !average.isString()) {
      throw BadInput(file, "average", "expected the weights' moving average");
    }
    ema = LoadCnnModelBytes(average.toStringRef(), file);
    saved_optim = std::make_unique<torch::serialize::InputArchive>();
    a.read("optimizer", *saved_optim);
  }
  torch::optim::Adam optim(net->parameters(), torch::optim::AdamOptions(o.lr).weight_decay(1e-4));
  if (saved_optim) optim.load(*saved_optim);
  net->train();
  // The categories that some training set annotates: the model written keeps
  // only their heatmap channels, and validation reads only them (a channel no
  // set annotates gets no gradient and, left in, fills the 100 detections an
  // image may have with noise).
  std::set<int> annotated_set;
  for (const TrainSet& set : data.sets)
    annotated_set.insert(set.annotated.begin(), set.annotated.end());
  const std::vector<int> annotated(annotated_set.begin(), annotated_set.end());
  const bool prune = annotated.size() < data.categories.size();

  // An epoch: one pass over the images, but at least 25 iterations (so that
  // a small set is not validated and checkpointed at every step).
  const int epoch_len = std::max(25, data.images / o.batch);
  const int epochs = (o.iterations + epoch_len - 1) / epoch_len;
  CnnTrainSummary summary;
  summary.start_iteration = start;
  summary.iterations = o.iterations;
  summary.epochs = epochs;
  const auto t0 = std::chrono::steady_clock::now();
  double sum_total = 0, sum_heat = 0, sum_box = 0, sum_off = 0, sum_obs = 0;
  int n_sum = 0;
  for (int it = start; it < o.iterations; ++it) {
    const double lr = LearningRate(o, it);
    for (auto& group : optim.param_groups()) {
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    }
    const Batch b = MakeBatch(data, o, it);
    const CnnOutput out = net->forward(b.images);
    const Losses l = ComputeLosses(out, b, o.offsets_on_predicted_box);
    optim.zero_grad();
    l.total.backward();
    torch::nn::utils::clip_grad_norm_(net->parameters(), 10.0);
    optim.step();
    UpdateAverage(ema, net, AverageDecay(o, it));
    const double total = l.total.item<double>();
    if (!std::isfinite(total)) {
      throw Failure("training diverged at iteration " + std::to_string(it) +
                    " (loss not finite); lower --lr");
    }
    sum_total += total;
    sum_heat += l.heat.item<double>();
    sum_box += l.box.item<double>();
    sum_off += l.offsets.item<double>();
    sum_obs += l.obs.item<double>();
    ++n_sum;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double left = elapsed / (it + 1 - start) * (o.iterations - it - 1);
    if (o.progress) {
      const int width = 30;
      const int done = static_cast<int>(double(it + 1) / o.iterations * width);
      std::fprintf(stderr, "\r[%s%s] %d/%d loss %.3f  %s left ", std::string(done, '#').c_str(),
                   std::string(width - done, '.').c_str(), it + 1, o.iterations, sum_total / n_sum,
                   Clock(left).c_str());
      std::fflush(stderr);
    }
    const bool epoch_end = (it + 1) % epoch_len == 0 || it + 1 == o.iterations;
    if (!epoch_end) continue;
    const int epoch = (it + 1 + epoch_len - 1) / epoch_len;
    Json e = {{"epoch", epoch},
              {"iteration", it + 1},
              {"loss", sum_total / n_sum},
              {"heat", sum_heat / n_sum},
              {"box", sum_box / n_sum},
              {"offsets", sum_off / n_sum},
              {"obs", sum_obs / n_sum},
              {"lr", lr}};
    std::string val_text;
    if (!o.val.empty() && o.validate) {
      EllipseNet val_net = prune ? PruneCategories(ema, annotated) : ema;
      val_net->eval();
      CnnDetectOptions d;
      d.threads = o.threads;
      const std::vector<Detection> dets = DetectDataset(val_net, o.val, d);
      e["val"] = o.validate(o.val, dets);
      for (const auto& [k, v] : e["val"].items()) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " val %s %.1f", k.c_str(),
                      v.is_number() ? v.get<double>() : NAN);
        val_text += buf;
      }
    }
    history.push_back(e);
    WriteCheckpoint(CheckpointPath(o.out), net, ema, optim, it + 1, options, history);
    if (o.progress) std::fprintf(stderr, "\r%*s\r", 80, "");
    std::printf(
        "epoch %d/%d it %d/%d loss %.4f (heat %.4f box %.4f offsets %.4f obs "
        "%.4f) lr %.2e%s  %s elapsed, %s left\n",
        epoch, epochs, it + 1, o.iterations, sum_total / n_sum, sum_heat / n_sum, sum_box / n_sum,
        sum_off / n_sum, sum_obs / n_sum, lr, val_text.c_str(), Clock(elapsed).c_str(),
        Clock(left).c_str());
    std::fflush(stdout);
    sum_total = sum_heat = sum_box = sum_off = sum_obs = 0;
    n_sum = 0;
  }
  net = prune ? PruneCategories(ema, annotated) : ema;
  net->eval();
  net->config.training = {
      {"options", options}, {"command", o.command}, {"threads", o.threads}, {"history", history}};
  WriteCnnModel(o.out, net);
  summary.history = history;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace occ::cnn
