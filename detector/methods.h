// The bundled detectors, one visible mask at a time (SPEC section 5 fields):
//  - bbox: the visible box, its inscribed ellipse (InscribedEllipse);
//  - maskfit: the 2D MVEE of the visible region (the paper's Mask R-CNN+);
//  - ellipse-unc: FitVisibleEllipse, then the UncModel's offset correction,
//    six offset sigmas and sigma_obs (the paper's Ellipse R-CNN+); its score
//    is exp(-sigma_obs), a quality estimate;
// and oracle-noise (oracle.h). bbox and maskfit score FreeBoundaryScore
// (silhouette.h): the share of the mask's boundary that is the object's own
// silhouette, not a nearer surface or the image border. Every detection
// carries the mask's obj_id and inst_id, its box and Q, and the offsets of
// its ellipse on Q. Masks whose Q has no size (one pixel) give none.
#pragma once

#include <optional>
#include <string>

#include "dataset/detections_file.h"
#include "detector/image_input.h"
#include "detector/unc_model.h"

namespace occ {

enum class Method { kBbox, kMaskfit, kEllipseUnc, kOracleNoise };

// BadInput (field "--method") for an unknown name.
Method ParseMethod(const std::string& name);
const char* MethodName(Method m);

// Mask-based methods (not the oracle); nullopt for a mask too small for Q.
// model is needed for kEllipseUnc only.
std::optional<Detection> DetectInstance(const ImageInput& image, int mask_index, Method method,
                                        const UncModel* model);

// What ellipse-unc computes before its model: the fit, its offsets on Q and
// its features (shared with training).
struct FitResult {
  Silhouette silhouette;
  EllipseFit fit;
  Square q;
  Offsets offsets{};
  Features features{};
};
std::optional<FitResult> FitInstance(const ImageInput& image, int mask_index);

// The bundled default model (detector/models/ellipse_unc_default.json,
// compiled in).
const UncModel& DefaultUncModel();

}  // namespace occ
