#include "detector/cnn/cnn_loss.h"

#include "geometry/ellipse.h"

namespace occ::cnn {
namespace {

torch::Tensor SmoothL1(const torch::Tensor& x) {
  const torch::Tensor ax = x.abs();
  return torch::where(ax <= 1, 0.5 * x * x, ax - 0.5);
}

struct Normalised {
  torch::Tensor x, y, a, b, theta;
};

// Eq. 4 from offsets.
Normalised FromOffsets(const torch::Tensor& d, double s_min) {
  const torch::Tensor s = (2 * torch::exp(d.select(-1, 5)) - 1).clamp_min(s_min);
  return {d.select(-1, 0) / s, d.select(-1, 1) / s, 0.5 * torch::exp(d.select(-1, 2)) / s,
          0.5 * torch::exp(d.select(-1, 3)) / s, kPi * d.select(-1, 4)};
}

}  // namespace

torch::Tensor FocalLoss(const torch::Tensor& logits, const torch::Tensor& target,
                        const torch::Tensor& channels) {
  const torch::Tensor p = torch::sigmoid(logits).clamp(1e-4, 1 - 1e-4);
  const torch::Tensor pos = target.eq(1).to(p.dtype());
  torch::Tensor neg = 1 - pos;
  if (channels.defined()) neg = neg * channels.unsqueeze(-1).unsqueeze(-1);
  const torch::Tensor pos_loss = torch::log(p) * (1 - p).pow(2) * pos;
  const torch::Tensor neg_loss = torch::log(1 - p) * p.pow(2) * (1 - target).pow(4) * neg;
  const torch::Tensor n = pos.sum().clamp_min(1);
  return -(pos_loss.sum() + neg_loss.sum()) / n;
}

torch::Tensor RectifiedThetaDiff(const torch::Tensor& g, const torch::Tensor& p) {
  const torch::Tensor phi = kPi * (g - p);
  const torch::Tensor s = torch::sin(phi), c = torch::cos(phi);
  const torch::Tensor r = torch::where(c >= 0, torch::atan2(s, c), torch::atan2(-s, -c));
  return r / kPi;
}

torch::Tensor OffsetDiff(const torch::Tensor& gt, const torch::Tensor& pred) {
  torch::Tensor diff = gt - pred;
  const torch::Tensor t = RectifiedThetaDiff(gt.select(-1, 4), pred.select(-1, 4));
  return torch::cat({diff.narrow(-1, 0, 4), t.unsqueeze(-1), diff.narrow(-1, 5, 1)}, -1);
}

torch::Tensor OffsetKLLoss(const torch::Tensor& diff, const torch::Tensor& alpha) {
  return torch::exp(-alpha) * SmoothL1(diff) + 0.5 * alpha;
}

torch::Tensor NormalisedDivergence(const torch::Tensor& gt, const torch::Tensor& pred,
                                   double s_min) {
  const Normalised g = FromOffsets(gt, s_min), p = FromOffsets(pred, s_min);
  // Sigma_p^-1 = T_p diag(1/a^2, 1/b^2) T_p^T, Sigma_g = T_g diag(a^2, b^2) T_g^T.
  const torch::Tensor cp = torch::cos(p.theta), sp = torch::sin(p.theta);
  const torch::Tensor ia = 1 / (p.a * p.a), ib = 1 / (p.b * p.b);
  const torch::Tensor i00 = cp * cp * ia + sp * sp * ib;
  const torch::Tensor i11 = sp * sp * ia + cp * cp * ib;
  const torch::Tensor i01 = cp * sp * (ia - ib);
  const torch::Tensor cg = torch::cos(g.theta), sg = torch::sin(g.theta);
  const torch::Tensor ga = g.a * g.a, gb = g.b * g.b;
  const torch::Tensor g00 = cg * cg * ga + sg * sg * gb;
  const torch::Tensor g11 = sg * sg * ga + cg * cg * gb;
  const torch::Tensor g01 = cg * sg * (ga - gb);
  const torch::Tensor trace = i00 * g00 + 2 * i01 * g01 + i11 * g11;
  const torch::Tensor dx = p.x - g.x, dy = p.y - g.y;
  const torch::Tensor maha = i00 * dx * dx + 2 * i01 * dx * dy + i11 * dy * dy;
  const torch::Tensor logdet =
      2 * (torch::log(p.a) + torch::log(p.b) - torch::log(g.a) - torch::log(g.b));
  return 0.5 * trace + 0.5 * maha - 1 + 0.5 * logdet;
}

namespace {

struct CellBox {
  torch::Tensor cx, cy, w, h;  // px, centres from the cell's origin
};

CellBox Decode(const torch::Tensor& b, int stride) {
  return {stride * b.select(-1, 2), stride * b.select(-1, 3),
          stride * torch::exp(b.select(-1, 0).clamp(-5, 8)),
          stride * torch::exp(b.select(-1, 1).clamp(-5, 8))};
}

}  // namespace

torch::Tensor OffsetsOnPredictedBox(const torch::Tensor& delta, const torch::Tensor& gt_box,
                                    const torch::Tensor& box, const torch::Tensor& el, int stride) {
  const CellBox g = Decode(gt_box, stride), p = Decode(box, stride);
  const torch::Tensor dx = delta.select(-1, 0) - (p.cx - g.cx) / el;
  const torch::Tensor dy = delta.select(-1, 1) - (p.cy - g.cy) / el;
  const torch::Tensor s = torch::sqrt(p.w * p.w + p.h * p.h) / el;
  const torch::Tensor ds = torch::log1p((s - 1) / 2);
  return torch::cat({dx.unsqueeze(-1), dy.unsqueeze(-1), delta.narrow(-1, 2, 3), ds.unsqueeze(-1)},
                    -1);
}

torch::Tensor CentreBoxIoU(const torch::Tensor& a, const torch::Tensor& b, int stride) {
  const CellBox p = Decode(a, stride), q = Decode(b, stride);
  const torch::Tensor iw =
      (torch::min(p.cx + p.w / 2, q.cx + q.w / 2) - torch::max(p.cx - p.w / 2, q.cx - q.w / 2))
          .clamp_min(0);
  const torch::Tensor ih =
      (torch::min(p.cy + p.h / 2, q.cy + q.h / 2) - torch::max(p.cy - p.h / 2, q.cy - q.h / 2))
          .clamp_min(0);
  const torch::Tensor inter = iw * ih;
  return inter / (p.w * p.h + q.w * q.h - inter);
}

torch::Tensor ObservationLoss(const torch::Tensor& divergence, const torch::Tensor& alpha_d) {
  return torch::exp(-alpha_d) * SmoothL1(divergence) + 0.5 * alpha_d;
}

}  // namespace occ::cnn
