#include "detector/cnn/cnn_net.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "dataset/atomic_io.h"
#include "util/error.h"
#include "util/threads.h"

namespace occ::cnn {
namespace {

namespace nn = torch::nn;

nn::Sequential ConvBnRelu(int in, int out, int stride) {
  return nn::Sequential(
      nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)),
      nn::BatchNorm2d(out), nn::ReLU(nn::ReLUOptions(true)));
}

nn::Sequential Stage(int in, int out) {
  nn::Sequential s = ConvBnRelu(in, out, 2);
  s->push_back(ResBlock(out));
  return s;
}

nn::Sequential Head(int in, int mid, int out, double bias) {
  nn::Sequential h(nn::Conv2d(nn::Conv2dOptions(in, mid, 3).padding(1)),
                   nn::ReLU(nn::ReLUOptions(true)), nn::Conv2d(nn::Conv2dOptions(mid, out, 1)));
  auto last = h->ptr<nn::Conv2dImpl>(2);
  torch::NoGradGuard g;
  last->bias.fill_(bias);
  last->weight.normal_(0, 0.01);
  return h;
}

torch::Tensor Up(const torch::Tensor& x, const torch::Tensor& like) {
  return torch::nn::functional::interpolate(
      x, torch::nn::functional::InterpolateFuncOptions()
             .size(std::vector<int64_t>{like.size(2), like.size(3)})
             .mode(torch::kNearest));
}

}  // namespace

Json CnnConfigToJson(const CnnConfig& c) {
  Json j = {{"arch", c.arch},        {"input_long", c.input_long}, {"width", c.width},
            {"head", c.head},        {"stride", kStride},          {"categories", c.categories},
            {"training", c.training}};
  if (!c.calibration.is_null()) j["calibration"] = c.calibration;
  return j;
}

std::map<std::string, std::array<double, 6>> ParseSigmaScale(
    const Json& calibration, const std::vector<std::string>& categories, const std::string& file) {
  std::map<std::string, std::array<double, 6>> out;
  if (calibration.is_null()) return out;
  const char* field = "config.calibration.sigma_scale";
  if (!calibration.is_object() || !calibration.contains("sigma_scale") ||
      !calibration.at("sigma_scale").is_object()) {
    throw BadInput(file, field, "expected an object of category: [6 factors]");
  }
  for (const auto& [category, v] : calibration.at("sigma_scale").items()) {
    const std::string f = std::string(field) + "." + category.substr(0, 80);
    if (std::find(categories.begin(), categories.end(), category) == categories.end()) {
      throw BadInput(file, f, "not one of the model's categories");
    }
    if (!v.is_array() || v.size() != 6) {
      throw BadInput(file, f, "expected 6 factors (dx, dy, da, db, dtheta, ds)");
    }
    std::array<double, 6> s;
    for (int k = 0; k < 6; ++k) {
      if (!v[k].is_number() || !(v[k].get<double>() > 0) || !std::isfinite(v[k].get<double>()) ||
          v[k].get<double>() > 1e6) {
        throw BadInput(file, f, "expected factors in (0, 1e6]");
      }
      s[k] = v[k].get<double>();
    }
    out[category] = s;
  }
  return out;
}

CnnConfig CnnConfigFromJson(const Json& j, const std::string& file) {
  CnnConfig c;
  auto get = [&](const char* key) -> const Json& {
    if (!j.is_object() || !j.contains(key)) {
      throw BadInput(file, std::string("config.") + key, "missing");
    }
    return j.at(key);
  };
  auto integer = [&](const char* key, int lo, int hi) {
    const Json& v = get(key);
    if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi) {
      throw BadInput(
          file, std::string("config.") + key,
          "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v.get<int>();
  };
  const Json& arch = get("arch");
  if (!arch.is_string() || arch.get<std::string>() != kCnnArch) {
    throw BadInput(file, "config.arch",
                   std::string("expected architecture '") + kCnnArch + "', found " +
                       arch.dump().substr(0, 80) +
                       " (a model of another occbench version: retrain it)");
  }
  c.input_long = integer("input_long", 32, 4096);
  c.width = integer("width", 4, 512);
  c.head = integer("head", 4, 512);
  if (integer("stride", 1, 64) != kStride) {
    throw BadInput(file, "config.stride", "expected " + std::to_string(kStride));
  }
  const Json& cats = get("categories");
  if (!cats.is_array() || cats.empty()) {
    throw BadInput(file, "config.categories", "expected a non-empty list of category names");
  }
  for (const Json& x : cats) {
    if (!x.is_string() || x.get<std::string>().empty()) {
      throw BadInput(file, "config.categories", "expected category names");
    }
    c.categories.push_back(x.get<std::string>());
  }
  if (j.contains("training")) c.training = j.at("training");
  if (j.contains("calibration")) {
    c.calibration = j.at("calibration");
    c.sigma_scale = ParseSigmaScale(c.calibration, c.categories, file);
  }
  return c;
}

ResBlockImpl::ResBlockImpl(int c) {
  c1 = register_module("c1", nn::Conv2d(nn::Conv2dOptions(c, c, 3).padding(1).bias(false)));
  b1 = register_module("b1", nn::BatchNorm2d(c));
  c2 = register_module("c2", nn::Conv2d(nn::Conv2dOptions(c, c, 3).padding(1).bias(false)));
  b2 = register_module("b2", nn::BatchNorm2d(c));
}

torch::Tensor ResBlockImpl::forward(torch::Tensor x) {
  torch::Tensor y = torch::relu(b1(c1(x)));
  y = b2(c2(y));
  return torch::relu(x + y);
}

EllipseNetImpl::EllipseNetImpl(const CnnConfig& c) : config(c) {
  const int w = c.width, h = c.head;
  const int C = static_cast<int>(c.categories.size());
  stem = register_module("stem", ConvBnRelu(3, w, 2));
  s2 = register_module("s2", Stage(w, w));
  s3 = register_module("s3", Stage(w, 2 * w));
  s4 = register_module("s4", Stage(2 * w, 3 * w));
  s5 = register_module("s5", Stage(3 * w, 4 * w));
  lat5 = register_module("lat5", nn::Conv2d(nn::Conv2dOptions(4 * w, h, 1)));
  lat4 = register_module("lat4", nn::Conv2d(nn::Conv2dOptions(3 * w, h, 1)));
  lat3 = register_module("lat3", nn::Conv2d(nn::Conv2dOptions(2 * w, h, 1)));
  lat2 = register_module("lat2", nn::Conv2d(nn::Conv2dOptions(w, h, 1)));
  fuse4 = register_module("fuse4", ConvBnRelu(h, h, 1));
  fuse3 = register_module("fuse3", ConvBnRelu(h, h, 1));
  fuse2 = register_module("fuse2", ConvBnRelu(h, h, 1));
  // CenterNet's prior: sigmoid(-2.19) = 0.1 everywhere at the start.
  heat_head = register_module("heat_head", Head(h, h, C, -2.19));
  reg_head = register_module("reg_head", Head(h, h, kRegChannels, 0.0));
}

CnnOutput EllipseNetImpl::forward(torch::Tensor x) {
  const torch::Tensor f1 = stem->forward(x);
  const torch::Tensor f2 = s2->forward(f1);
  const torch::Tensor f3 = s3->forward(f2);
  const torch::Tensor f4 = s4->forward(f3);
  const torch::Tensor f5 = s5->forward(f4);
  torch::Tensor p = lat5(f5);
  p = fuse4->forward(Up(p, f4) + lat4(f4));
  p = fuse3->forward(Up(p, f3) + lat3(f3));
  p = fuse2->forward(Up(p, f2) + lat2(f2));
  return {heat_head->forward(p), reg_head->forward(p)};
}

std::string SaveCnnModelBytes(EllipseNet& net) {
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kCnnModelFormat)));
  archive.write("config", c10::IValue(CnnConfigToJson(net->config).dump()));
  torch::serialize::OutputArchive weights;
  net->save(weights);
  archive.write("weights", weights);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void WriteCnnModel(const std::filesystem::path& path, EllipseNet& net) {
  WriteFileAtomic(path, SaveCnnModelBytes(net));
}

EllipseNet LoadCnnModelBytes(const std::string& bytes, const std::string& file) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(bytes.data(), bytes.size());
  } catch (const c10::Error&) {
    throw BadInput(file, "",
                   std::string("not an ellipse-cnn model file (expected a "
                               "torch archive of format ") +
                       kCnnModelFormat + ")");
  }
  c10::IValue format, config;
  if (!archive.try_read("format", format) || !format.isString()) {
    throw BadInput(file, "format", std::string("missing: expected ") + kCnnModelFormat);
  }
  if (format.toStringRef() == "occbench-ellipse-cnn-checkpoint/1") {
    // A training checkpoint holds the model's bytes: detect with a run
    // that is still going (or was killed).
    c10::IValue model;
    if (!archive.try_read("model", model) || !model.isString()) {
      throw BadInput(file, "model", "missing from the checkpoint");
    }
    return LoadCnnModelBytes(model.toStringRef(), file);
  }
  if (format.toStringRef() != kCnnModelFormat) {
    throw BadInput(file, "format",
                   std::string("expected ") + kCnnModelFormat + ", found '" +
                       format.toStringRef().substr(0, 80) + "'");
  }
  if (!archive.try_read("config", config) || !config.isString()) {
    throw BadInput(file, "config", "missing: expected the model's JSON");
  }
  Json j;
  try {
    j = Json::parse(config.toStringRef());
  } catch (const Json::exception&) {
    throw BadInput(file, "config", "not JSON");
  }
  EllipseNet net(CnnConfigFromJson(j, file));
  // torch's load replaces each tensor whatever its shape: check them.
  std::vector<std::pair<std::string, std::vector<int64_t>>> shapes;
  for (const auto& p : net->named_parameters()) {
    shapes.emplace_back(p.key(), p.value().sizes().vec());
  }
  for (const auto& b : net->named_buffers()) {
    shapes.emplace_back(b.key(), b.value().sizes().vec());
  }
  try {
    torch::serialize::InputArchive weights;
    archive.read("weights", weights);
    net->load(weights);
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    throw BadInput(file, "weights",
                   "do not match the architecture in config (" +
                       what.substr(0, what.find('\n')).substr(0, 160) + ")");
  }
  std::map<std::string, std::vector<int64_t>> loaded;
  for (const auto& p : net->named_parameters()) {
    loaded[p.key()] = p.value().sizes().vec();
  }
  for (const auto& b : net->named_buffers()) {
    loaded[b.key()] = b.value().sizes().vec();
  }
  for (const auto& [name, shape] : shapes) {
    if (loaded[name] != shape) {
      throw BadInput(file, "weights." + name, "shape differs from the architecture in config");
    }
  }
  net->eval();
  return net;
}

EllipseNet ReadCnnModel(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw BadInput(path.string(), "", "no such model file");
  }
  return LoadCnnModelBytes(ReadFileBytes(path), path.string());
}

void SetTorchThreads(int threads) {
  static bool interop_set = false;
  if (!interop_set) {
    try {
      at::set_num_interop_threads(1);
    } catch (const c10::Error&) {
      // Already started (a second call in one process): keep it.
    }
    interop_set = true;
  }
  torch::set_num_threads(ResolveThreads(threads));
}

}  // namespace occ::cnn
