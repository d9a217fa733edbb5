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
torch::Tensor InputTensor(const ImageRgb8& rgb, int input_long, int* canvas_w, int* canvas_h);

// Detections of one image (dataset pixels), in descending score; only of
// the categories c with allowed[c] when allowed is given.
std::vector<Detection> DetectImage(EllipseNet& net, const ImageRgb8& rgb, int scene_id, int im_id,
                                   const CnnDetectOptions& options,
                                   const std::vector<bool>* allowed = nullptr);

// The model's categories that the dataset's models_info.json has (a model
// trained on duck, cup and fruit reports only cups on a set of cups). The
// dataset's categories the model does not know go to *unknown. BadInput
// naming models_info.json when the two share none.
std::vector<bool> DatasetCategories(const EllipseNet& net, const std::filesystem::path& dir,
                                    std::vector<std::string>* unknown);

// The same on a loaded network (training's validation); *unknown gets the
// dataset's categories the model does not detect (DatasetCategories).
std::vector<Detection> DetectDataset(EllipseNet& net, const std::filesystem::path& dir,
                                     const CnnDetectOptions& options, int* images = nullptr,
                                     std::vector<std::string>* unknown = nullptr);

}  // namespace occ::cnn
