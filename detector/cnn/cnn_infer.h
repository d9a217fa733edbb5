// ellipse-cnn inference on a loaded network (torch): the pieces that
// RunCnnDetector (cnn_detect.h) and training's validation share.
#pragma once

#include <filesystem>
#include <vector>

#include "dataset/detections_file.h"
#include "dataset/png_io.h"
#include "detector/cnn/cnn_detect.h"
#include "detector/cnn/cnn_net.h"

namespace occ::cnn {

// The network's input for an image: [1, 3, H', W'] (see cnn_net.h), and the
// canvas size before padding.
torch::Tensor InputTensor(const ImageRgb8& rgb, int input_long, int* canvas_w,
                          int* canvas_h);

// Detections of one image (dataset pixels), in descending score.
std::vector<Detection> DetectImage(EllipseNet& net, const ImageRgb8& rgb,
                                   int scene_id, int im_id,
                                   const CnnDetectOptions& options);

// The same on a loaded network (training's validation).
std::vector<Detection> DetectDataset(EllipseNet& net,
                                     const std::filesystem::path& dir,
                                     const CnnDetectOptions& options,
                                     int* images = nullptr);

}  // namespace occ::cnn
