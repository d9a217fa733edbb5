// ellipse-cnn's network: a one-stage, anchor-free detector on the RGB image
// alone (CenterNet's design: a heatmap of visible-box centres per category),
// whose regression head predicts, at each centre, the visible box (hence Q,
// SPEC section 2), the six ellipse offsets of paper eq. 1 relative to Q, their
// six log-variances alpha = log(sigma^2) (eq. 7) and the observation
// log-variance alpha_d (eq. 9).
//
// Input: the image resized so that its longer side is CnnConfig::input_long
// (pixel centres map as x' = f x + (f - 1) / 2, f = input_long / max(W, H),
// as OpenCV's resize does), RGB in [0, 1] minus 0.5, padded at the right and
// bottom to a multiple of 32. Output at stride 4.
//
// Backbone: a stem and four residual stages (strides 2 .. 32, channels w, w,
// 2w, 3w, 4w), a top-down path with lateral 1x1 convolutions back to stride
// 4, and two heads of a 3x3 and a 1x1 convolution.
//
// Model files ("occbench-ellipse-cnn/1") are torch archives holding the
// format tag, the configuration as JSON (architecture name, sizes,
// categories, how it was trained) and the weights; ReadCnnModel refuses
// another format, architecture or shape with BadInput naming the file.
#pragma once

#include <torch/torch.h>

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dataset/json_util.h"

namespace occ::cnn {

inline constexpr char kCnnModelFormat[] = "occbench-ellipse-cnn/1";
inline constexpr char kCnnArch[] = "centernet-res4/1";
inline constexpr int kStride = 4;

// Channels of the regression head's output, in this order.
enum RegChannel {
  kRegLogW = 0,  // log(w / kStride) of the visible box (canvas px)
  kRegLogH,
  kRegOffX,  // centre - cell, in cells
  kRegOffY,
  kRegDelta,                   // 6: paper eq. 1 offsets
  kRegAlpha = kRegDelta + 6,   // 6: log sigma^2 of the offsets
  kRegAlphaD = kRegAlpha + 6,  // log sigma_d^2
  kRegChannels
};

struct CnnConfig {
  std::string arch = kCnnArch;
  int input_long = 256;                 // the image's longer side at the network input
  int width = 32;                       // channels of the first stage
  int head = 64;                        // channels of the decoder and heads
  std::vector<std::string> categories;  // heatmap channel c is categories[c]
  Json training = Json::object();       // how it was trained (free-form)
  // Post-hoc recalibration (`calibrate-detector`): null, or {"sigma_scale":
  // {category: [6 factors]}, ...how it was fitted}; a detection's sigma is
  // exp(alpha / 2) times its category's factor (1 for a category without).
  Json calibration = nullptr;
  std::map<std::string, std::array<double, 6>> sigma_scale;  // parsed
};

Json CnnConfigToJson(const CnnConfig& c);
// BadInput naming file and field for unknown arch or bad sizes.
CnnConfig CnnConfigFromJson(const Json& j, const std::string& file);
// calibration's sigma_scale (CnnConfig); BadInput naming file and field for
// a category the model does not have or factors not in (0, 1e6].
std::map<std::string, std::array<double, 6>> ParseSigmaScale(
    const Json& calibration, const std::vector<std::string>& categories, const std::string& file);

struct ResBlockImpl : torch::nn::Module {
  explicit ResBlockImpl(int c);
  torch::Tensor forward(torch::Tensor x);
  torch::nn::Conv2d c1{nullptr}, c2{nullptr};
  torch::nn::BatchNorm2d b1{nullptr}, b2{nullptr};
};
TORCH_MODULE(ResBlock);

struct CnnOutput {
  torch::Tensor heat;  // [N, C, H/4, W/4] logits
  torch::Tensor reg;   // [N, kRegChannels, H/4, W/4]
};

struct EllipseNetImpl : torch::nn::Module {
  explicit EllipseNetImpl(const CnnConfig& config);
  CnnOutput forward(torch::Tensor x);

  CnnConfig config;
  torch::nn::Sequential stem{nullptr}, s2{nullptr}, s3{nullptr}, s4{nullptr}, s5{nullptr};
  torch::nn::Conv2d lat5{nullptr}, lat4{nullptr}, lat3{nullptr}, lat2{nullptr};
  torch::nn::Sequential fuse4{nullptr}, fuse3{nullptr}, fuse2{nullptr};
  torch::nn::Sequential heat_head{nullptr}, reg_head{nullptr};
};
TORCH_MODULE(EllipseNet);

// Serialised model bytes (format tag, config JSON, weights).
std::string SaveCnnModelBytes(EllipseNet& net);
void WriteCnnModel(const std::filesystem::path& path, EllipseNet& net);
// `file` names the source in messages.
EllipseNet LoadCnnModelBytes(const std::string& bytes, const std::string& file);
EllipseNet ReadCnnModel(const std::filesystem::path& path);

// The bundled default model (detector/models/ellipse_cnn_default.pt,
// compiled into the executable). BadInput if the build has none.
EllipseNet DefaultCnnModel();
bool HasDefaultCnnModel();

// One place for torch's thread counts (intra-op; inter-op is 1).
void SetTorchThreads(int threads);

}  // namespace occ::cnn
