#include "detector/methods.h"

#include <cmath>

#include "detector/default_model.h"
#include "util/error.h"

namespace occ {

Method ParseMethod(const std::string& name) {
  if (name == "bbox") return Method::kBbox;
  if (name == "maskfit") return Method::kMaskfit;
  if (name == "ellipse-unc") return Method::kEllipseUnc;
  if (name == "oracle-noise") return Method::kOracleNoise;
  throw BadInput("", "--method",
                 "expected bbox, maskfit, ellipse-unc or oracle-noise, got '" + name + "'");
}

const char* MethodName(Method m) {
  switch (m) {
    case Method::kBbox:
      return "bbox";
    case Method::kMaskfit:
      return "maskfit";
    case Method::kEllipseUnc:
      return "ellipse-unc";
    case Method::kOracleNoise:
      return "oracle-noise";
  }
  return "?";
}

std::optional<FitResult> FitInstance(const ImageInput& image, int mask_index) {
  const InstanceMask& m = image.masks.at(mask_index);
  FitResult r;
  r.q = SquareFromBox(m.Box());
  if (!(r.q.l > 0)) return std::nullopt;
  r.silhouette = AnalyseSilhouette(image, mask_index);
  r.fit = FitVisibleEllipse(r.silhouette);
  r.offsets = OffsetsFromEllipse(r.fit.ellipse, r.q);
  r.features = ComputeFeatures(r.silhouette, r.fit, r.q, image.K(0, 0));
  return r;
}

std::optional<Detection> DetectInstance(const ImageInput& image, int mask_index, Method method,
                                        const UncModel* model) {
  const InstanceMask& m = image.masks.at(mask_index);
  Detection d;
  d.scene_id = image.scene_id;
  d.im_id = image.im_id;
  d.obj_id = m.obj_id;
  d.inst_id = m.inst_id;
  d.bbox = m.Box();
  const Square q = SquareFromBox(d.bbox);
  if (!(q.l > 0)) return std::nullopt;
  d.q = q;
  switch (method) {
    case Method::kBbox:
      d.ellipse = InscribedEllipse(d.bbox);
      d.score = FreeBoundaryScore(AnalyseSilhouette(image, mask_index));
      break;
    case Method::kMaskfit: {
      const Silhouette s = AnalyseSilhouette(image, mask_index);
      d.ellipse = FitVisibleEllipse(s, FitOptions{1 << 30}).mvee;
      d.score = FreeBoundaryScore(s);
      break;
    }
    case Method::kEllipseUnc: {
      if (!model) throw Failure("ellipse-unc needs a model");
      const std::optional<FitResult> r = FitInstance(image, mask_index);
      if (!r) return std::nullopt;
      const UncPrediction p = PredictUnc(*model, r->features, r->offsets);
      const std::optional<Ellipse> e = EllipseFromOffsets(p.offsets, q);
      if (e) {
        d.ellipse = *e;
        d.offsets = p.offsets;
      } else {
        d.ellipse = r->fit.ellipse;
      }
      d.sigma = p.sigma;
      d.sigma_obs = p.sigma_obs;
      d.score = std::exp(-p.sigma_obs);
      break;
    }
    case Method::kOracleNoise:
      throw Failure("oracle-noise is not a mask-based method");
  }
  if (!d.offsets) d.offsets = OffsetsFromEllipse(*d.ellipse, q);
  return d;
}

const UncModel& DefaultUncModel() {
  static const UncModel model =
      DecodeModel(kDefaultUncModelJson, "detector/models/ellipse_unc_default.json");
  return model;
}

}  // namespace occ
